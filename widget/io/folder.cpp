// Folder listing and content sniffing shared by the DICOM and TIFF readers (a folder of slices
// is one volume) and by openInput's dispatch.
#include "io/readers.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <sys/stat.h>

namespace polyiso::io {

namespace {

/// Up to `n` bytes from the start of a regular file ("" if it cannot be read).
std::string head(const std::string& path, std::size_t n)
{
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
        return {};
    std::ifstream in(path, std::ios::binary);
    std::string s(n, '\0');
    in.read(&s[0], std::streamsize(n));
    s.resize(std::size_t(std::max<std::streamsize>(in.gcount(), 0)));
    return s;
}

} // namespace

bool isDicomFile(const std::string& path)
{
    const std::string h = head(path, 132);
    return h.size() == 132 && h.compare(128, 4, "DICM") == 0;
}

bool isTiffFile(const std::string& path)
{
    const std::string h = head(path, 4);
    return h == std::string("II*\0", 4) || h == std::string("MM\0*", 4) || h == std::string("II+\0", 4) ||
           h == std::string("MM\0+", 4);
}

bool isDirectory(const std::string& path)
{
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool naturalLess(const std::string& a, const std::string& b)
{
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
        const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
        if (da && db) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie])))
                ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je])))
                ++je;
            // Compare the runs as numbers: skip leading zeros, then the longer run is larger.
            std::size_t is = i, js = j;
            while (is + 1 < ie && a[is] == '0')
                ++is;
            while (js + 1 < je && b[js] == '0')
                ++js;
            if (ie - is != je - js)
                return ie - is < je - js;
            const int c = a.compare(is, ie - is, b, js, je - js);
            if (c != 0)
                return c < 0;
            if (ie - i != je - j)
                return ie - i < je - j; // equal values: fewer leading zeros first
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j])
                return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
            ++i;
            ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

std::vector<std::string> listFolder(const std::string& dir)
{
    DIR* d = ::opendir(dir.c_str());
    if (!d)
        fail(dir, std::string("cannot read the folder: ") + std::strerror(errno));
    std::vector<std::string> names;
    while (const dirent* e = ::readdir(d)) {
        if (e->d_name[0] == '.')
            continue;
        names.emplace_back(e->d_name);
        if (names.size() > 1000000) {
            ::closedir(d);
            fail(dir, "the folder holds more than a million entries");
        }
    }
    ::closedir(d);
    std::sort(names.begin(), names.end(), naturalLess);
    const std::string prefix = !dir.empty() && dir.back() == '/' ? dir : dir + "/";
    std::vector<std::string> files;
    for (const std::string& n : names) {
        struct stat st {};
        const std::string p = prefix + n;
        if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode))
            files.push_back(p);
    }
    return files;
}

} // namespace polyiso::io
