#include "scattered/pointset.h"

#include "scattered/kdtree.h"
#include "scattered/ply.h"

#include "core/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numeric>
#include <queue>
#include <random>
#include <sstream>

namespace polyiso {

namespace {

std::string extensionOf(const std::string& path)
{
    const auto slash = path.find_last_of("/\\");
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return {};
    return toLowerAscii(path.substr(dot + 1));
}

bool parseDouble(const char* b, const char* e, double& out)
{
    if (b < e && *b == '+')
        ++b;
    if (b == e)
        return false;
    const auto r = std::from_chars(b, e, out);
    return r.ec == std::errc() && r.ptr == e;
}

// Splits a line on whitespace and commas into [begin, end) tokens.
void tokenize(const char* b, const char* e, std::vector<std::pair<const char*, const char*>>& tokens)
{
    tokens.clear();
    const char* p = b;
    while (p < e) {
        while (p < e && (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r'))
            ++p;
        if (p >= e)
            break;
        const char* s = p;
        while (p < e && !(*p == ' ' || *p == '\t' || *p == ',' || *p == '\r'))
            ++p;
        tokens.emplace_back(s, p);
    }
}

// Strips a trailing comment ('#' or "//").
const char* commentStart(const char* b, const char* e)
{
    for (const char* p = b; p < e; ++p) {
        if (*p == '#')
            return p;
        if (*p == '/' && p + 1 < e && p[1] == '/')
            return p;
    }
    return e;
}

std::string token(const std::pair<const char*, const char*>& t)
{
    std::string s(t.first, t.second);
    if (s.size() > 40)
        s = s.substr(0, 40) + "...";
    return s;
}

} // namespace

Box3 PointSet::bounds() const
{
    Box3 b;
    if (positions.empty()) {
        b.lo = b.hi = glm::dvec3(0.0);
        return b;
    }
    b.lo = b.hi = positions[0];
    for (const auto& p : positions) {
        b.lo = glm::min(b.lo, p);
        b.hi = glm::max(b.hi, p);
    }
    return b;
}

void PointSet::validate()
{
    if (kind == Kind::Values && values.size() != positions.size())
        throw InputError(source + ": " + std::to_string(positions.size()) + " points but " + std::to_string(values.size())
                         + " values");
    if (kind == Kind::Oriented && normals.size() != positions.size())
        throw InputError(source + ": " + std::to_string(positions.size()) + " points but " + std::to_string(normals.size())
                         + " normals");
    for (std::size_t i = 0; i < positions.size(); ++i) {
        const auto& p = positions[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw InputError(source + ": point " + std::to_string(i + 1) + " has a coordinate that is not a finite number");
        if (kind == Kind::Values && !std::isfinite(values[i]))
            throw InputError(source + ": point " + std::to_string(i + 1) + " has a value that is not a finite number");
        if (kind == Kind::Oriented) {
            const auto& n = normals[i];
            if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z))
                throw InputError(source + ": point " + std::to_string(i + 1) + " has a normal that is not finite");
            // Scaled by the largest component first, so tiny (subnormal) and huge normals
            // normalise exactly instead of underflowing or overflowing in the squares.
            const double m = std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)});
            if (!(m > 0.0))
                throw InputError(source + ": point " + std::to_string(i + 1) + " has a zero-length normal");
            const glm::dvec3 u = n / m;
            normals[i] = u / glm::length(u);
        }
    }
}

PointSet parsePointText(const std::string& text, const std::string& source)
{
    PointSet set;
    set.source = source;
    std::vector<std::pair<const char*, const char*>> tokens;
    std::size_t columns = 0;
    long long declaredCount = -1;
    std::size_t lineNo = 0;
    const char* p = text.data();
    const char* end = p + text.size();
    if (text.find('\0') != std::string::npos)
        throw InputError(source + ": contains NUL bytes: not a text point file");
    while (p < end) {
        const char* nl = static_cast<const char*>(std::memchr(p, '\n', std::size_t(end - p)));
        const char* le = nl ? nl : end;
        ++lineNo;
        tokenize(p, commentStart(p, le), tokens);
        p = nl ? nl + 1 : end;
        if (tokens.empty())
            continue;
        const std::string where = source + ": line " + std::to_string(lineNo) + ": ";
        if (columns == 0 && tokens.size() == 1 && set.positions.empty() && declaredCount < 0) {
            // .pts files start with the point count.
            double v = 0;
            if (!parseDouble(tokens[0].first, tokens[0].second, v) || v < 0 || v != std::floor(v) || v > 1e12)
                throw InputError(where + "expected a point count or 'x y z value' / 'x y z nx ny nz', found '"
                                 + token(tokens[0]) + "'");
            declaredCount = static_cast<long long>(v);
            continue;
        }
        if (columns == 0) {
            if (tokens.size() != 4 && tokens.size() != 6)
                throw InputError(where + "expected 4 numbers (x y z value) or 6 (x y z nx ny nz), found "
                                 + std::to_string(tokens.size()) + " fields");
            columns = tokens.size();
            set.kind = columns == 4 ? PointSet::Kind::Values : PointSet::Kind::Oriented;
        } else if (tokens.size() != columns) {
            throw InputError(where + "expected " + std::to_string(columns) + " fields like the first data line, found "
                             + std::to_string(tokens.size()));
        }
        double v[6];
        for (std::size_t c = 0; c < columns; ++c)
            if (!parseDouble(tokens[c].first, tokens[c].second, v[c]))
                throw InputError(where + "field " + std::to_string(c + 1) + " ('" + token(tokens[c]) + "') is not a number");
        for (std::size_t c = 0; c < columns; ++c)
            if (!std::isfinite(v[c]))
                throw InputError(where + "field " + std::to_string(c + 1) + " is not a finite number ('"
                                 + token(tokens[c]) + "')");
        set.positions.emplace_back(v[0], v[1], v[2]);
        if (columns == 4)
            set.values.push_back(v[3]);
        else
            set.normals.emplace_back(v[3], v[4], v[5]);
    }
    if (set.positions.empty())
        throw InputError(source + ": no points found");
    if (declaredCount >= 0 && std::size_t(declaredCount) != set.positions.size())
        throw InputError(source + ": the first line declares " + std::to_string(declaredCount) + " points but the file has "
                         + std::to_string(set.positions.size()));
    return set;
}

PointSet readPointText(const std::string& path) { return parsePointText(readWholeFile(path), path); }

PointSet parsePointCsv(const std::string& text, const std::string& source, const std::string& valueColumn)
{
    if (text.find('\0') != std::string::npos)
        throw InputError(source + ": contains NUL bytes: not a CSV file");
    std::vector<std::string> lines;
    {
        std::size_t b = 0;
        while (b < text.size()) {
            std::size_t e = text.find('\n', b);
            if (e == std::string::npos)
                e = text.size();
            lines.emplace_back(text.substr(b, e - b));
            b = e + 1;
        }
    }
    std::size_t headerLine = 0;
    while (headerLine < lines.size()) {
        const std::string& l = lines[headerLine];
        const auto nonSpace = l.find_first_not_of(" \t\r");
        if (nonSpace != std::string::npos && l[nonSpace] != '#')
            break;
        ++headerLine;
    }
    if (headerLine >= lines.size())
        throw InputError(source + ": empty CSV file (a header line naming x, y, z and a value or nx, ny, nz is needed)");
    std::vector<std::string> names;
    {
        std::stringstream ss(lines[headerLine]);
        std::string cell;
        while (std::getline(ss, cell, ',')) {
            std::string n;
            for (char c : cell)
                if (c != '"' && c != '\'' && c != '\r' && !std::isspace(static_cast<unsigned char>(c)))
                    n += c;
            names.push_back(toLowerAscii(n));
        }
    }
    auto find = [&](const std::string& n) -> int {
        for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] == n)
                return int(i);
        return -1;
    };
    const int ix = find("x"), iy = find("y"), iz = find("z");
    if (ix < 0 || iy < 0 || iz < 0)
        throw InputError(source + ": line " + std::to_string(headerLine + 1)
                         + ": the CSV header must name columns x, y and z (found '" + lines[headerLine].substr(0, 80) + "')");
    PointSet set;
    set.source = source;
    int iv = -1, inx = find("nx"), iny = find("ny"), inz = find("nz");
    const bool oriented = valueColumn.empty() && inx >= 0 && iny >= 0 && inz >= 0;
    if (!oriented) {
        if (!valueColumn.empty()) {
            iv = find(toLowerAscii(valueColumn));
            if (iv < 0)
                throw InputError(source + ": the CSV header has no column '" + valueColumn + "'");
        } else {
            for (const char* n : {"value", "scalar", "f", "v", "density"})
                if (iv < 0)
                    iv = find(n);
            if (iv < 0) {
                std::vector<int> others;
                for (int i = 0; i < int(names.size()); ++i)
                    if (i != ix && i != iy && i != iz)
                        others.push_back(i);
                if (others.size() != 1)
                    throw InputError(source + ": cannot tell which CSV column holds the values (name it 'value', or give "
                                     "nx, ny, nz for oriented points)");
                iv = others[0];
            }
        }
    }
    set.kind = oriented ? PointSet::Kind::Oriented : PointSet::Kind::Values;
    std::vector<std::pair<const char*, const char*>> cells;
    for (std::size_t li = headerLine + 1; li < lines.size(); ++li) {
        const std::string& l = lines[li];
        if (l.find_first_not_of(" \t\r") == std::string::npos || l[l.find_first_not_of(" \t\r")] == '#')
            continue;
        // Split on commas only (empty cells are errors).
        cells.clear();
        const char* b = l.data();
        const char* e = b + l.size();
        const char* s = b;
        for (const char* q = b;; ++q) {
            if (q == e || *q == ',') {
                const char* cb = s;
                const char* ce = q;
                while (cb < ce && (std::isspace(static_cast<unsigned char>(*cb)) || *cb == '"'))
                    ++cb;
                while (ce > cb && (std::isspace(static_cast<unsigned char>(ce[-1])) || ce[-1] == '"'))
                    --ce;
                cells.emplace_back(cb, ce);
                s = q + 1;
                if (q == e)
                    break;
            }
        }
        const std::string where = source + ": line " + std::to_string(li + 1) + ": ";
        if (cells.size() != names.size())
            throw InputError(where + "expected " + std::to_string(names.size()) + " columns like the header, found "
                             + std::to_string(cells.size()));
        auto num = [&](int c) {
            double v = 0;
            if (!parseDouble(cells[std::size_t(c)].first, cells[std::size_t(c)].second, v))
                throw InputError(where + "column '" + names[std::size_t(c)] + "' ('" + token(cells[std::size_t(c)])
                                 + "') is not a number");
            if (!std::isfinite(v))
                throw InputError(where + "column '" + names[std::size_t(c)] + "' is not a finite number");
            return v;
        };
        set.positions.emplace_back(num(ix), num(iy), num(iz));
        if (oriented)
            set.normals.emplace_back(num(inx), num(iny), num(inz));
        else
            set.values.push_back(num(iv));
    }
    if (set.positions.empty())
        throw InputError(source + ": the CSV file has a header but no data rows");
    return set;
}

PointSet readPointCsv(const std::string& path, const std::string& valueColumn)
{
    return parsePointCsv(readWholeFile(path), path, valueColumn);
}

PointSet readPointSet(const std::string& path, const std::string& valueName)
{
    const std::string ext = extensionOf(path);
    if (ext == "ply")
        return readPly(path, valueName);
    if (ext == "csv")
        return readPointCsv(path, valueName);
    return readPointText(path);
}

ShapeInfo analyseShape(const std::vector<glm::dvec3>& points, double relTol)
{
    ShapeInfo info;
    if (points.empty())
        return info;
    glm::dvec3 c(0.0);
    for (const auto& p : points)
        c += p;
    c /= double(points.size());
    info.centroid = c;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : points) {
        const Eigen::Vector3d d(p.x - c.x, p.y - c.y, p.z - c.z);
        cov += d * d.transpose();
    }
    cov /= double(points.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0); // ascending
    info.spread = glm::dvec3(std::sqrt(ev(2)), std::sqrt(ev(1)), std::sqrt(ev(0)));
    info.normal = glm::dvec3(es.eigenvectors()(0, 0), es.eigenvectors()(1, 0), es.eigenvectors()(2, 0));
    const double largest = info.spread.x;
    if (!(largest > 0.0)) {
        info.dimension = 0;
        return info;
    }
    info.dimension = 1 + (info.spread.y > relTol * largest ? 1 : 0) + (info.spread.z > relTol * largest ? 1 : 0);
    return info;
}

double estimateSurfaceNoise(const std::vector<glm::dvec3>& points, int k)
{
    const std::size_t n = points.size();
    if (n < 4)
        return 0.0;
    const PointIndex index(points);
    const std::size_t kk = std::min<std::size_t>(std::size_t(std::max(k, 3)), n);
    const std::size_t samples = std::min<std::size_t>(n, 2000);
    std::vector<double> rms(samples);
    std::vector<std::uint32_t> idx(kk);
    std::vector<double> d2(kk);
    std::vector<glm::dvec3> nb(kk);
    for (std::size_t s = 0; s < samples; ++s) {
        const std::size_t m = index.knn(points[s * n / samples], kk, idx.data(), d2.data());
        for (std::size_t a = 0; a < m; ++a)
            nb[a] = points[idx[a]];
        nb.resize(m);
        const ShapeInfo sh = analyseShape(nb);
        rms[s] = sh.spread.z; // standard deviation along the axis of least spread
        nb.resize(kk);
    }
    std::nth_element(rms.begin(), rms.begin() + std::ptrdiff_t(samples / 2), rms.end());
    return rms[samples / 2];
}

std::size_t mergeDuplicates(PointSet& set, double radius)
{
    if (set.size() < 2)
        return 0;
    // Radius 0 still merges exact duplicates (the kd-tree's test is d^2 < r^2).
    radius = std::max(radius, 1e-150);
    const PointIndex index(set.positions);
    std::vector<std::int64_t> owner(set.size(), -1);
    std::vector<PointIndex::Match> near;
    std::size_t merged = 0;
    std::vector<double> count(set.size(), 1.0);
    for (std::size_t i = 0; i < set.size(); ++i) {
        if (owner[i] >= 0)
            continue;
        owner[i] = std::int64_t(i);
        index.radius(set.positions[i], radius, near);
        for (const auto& m : near) {
            const std::size_t j = m.first;
            if (j == i || owner[j] >= 0)
                continue;
            owner[j] = std::int64_t(i);
            ++merged;
            count[i] += 1.0;
            if (set.kind == PointSet::Kind::Values)
                set.values[i] += set.values[j];
            else
                set.normals[i] += set.normals[j];
        }
    }
    if (merged == 0)
        return 0;
    std::size_t w = 0;
    for (std::size_t i = 0; i < set.size(); ++i) {
        if (owner[i] != std::int64_t(i))
            continue;
        set.positions[w] = set.positions[i];
        if (set.kind == PointSet::Kind::Values) {
            set.values[w] = set.values[i] / count[i];
        } else {
            const double len = glm::length(set.normals[i]);
            // A sum that cancels (opposite normals at one place) keeps nothing reliable: keep the first.
            set.normals[w] = len > 1e-6 * count[i] ? set.normals[i] / len : set.normals[i];
        }
        ++w;
    }
    set.positions.resize(w);
    if (set.kind == PointSet::Kind::Values)
        set.values.resize(w);
    else {
        set.normals.resize(w);
        for (auto& n : set.normals) {
            const double len = glm::length(n);
            if (len > 0)
                n /= len;
        }
    }
    return merged;
}

OrientationCheck checkOrientation(const PointSet& set, int k)
{
    OrientationCheck r;
    if (set.kind != PointSet::Kind::Oriented || set.size() < 2)
        return r;
    const PointIndex index(set.positions);
    const std::size_t kk = std::min<std::size_t>(std::size_t(k) + 1, set.size());
    std::vector<std::uint32_t> idx(kk);
    std::vector<double> d2(kk);
    for (std::size_t i = 0; i < set.size(); ++i) {
        const std::size_t n = index.knn(set.positions[i], kk, idx.data(), d2.data());
        for (std::size_t a = 0; a < n; ++a) {
            if (idx[a] == i)
                continue;
            ++r.pairs;
            if (glm::dot(set.normals[i], set.normals[idx[a]]) < -0.5)
                ++r.opposed;
        }
    }
    return r;
}

std::size_t orientNormals(PointSet& set, int k, Interrupter* intr)
{
    if (set.kind != PointSet::Kind::Oriented || set.size() == 0)
        return 0;
    const std::size_t n = set.size();
    const PointIndex index(set.positions);
    const std::size_t kk = std::min<std::size_t>(std::size_t(k) + 1, n);
    // Symmetric kNN graph as adjacency lists.
    std::vector<std::vector<std::uint32_t>> adj(n);
    {
        std::vector<std::uint32_t> idx(kk);
        std::vector<double> d2(kk);
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t m = index.knn(set.positions[i], kk, idx.data(), d2.data());
            for (std::size_t a = 0; a < m; ++a) {
                if (idx[a] == i)
                    continue;
                adj[i].push_back(idx[a]);
                adj[idx[a]].push_back(std::uint32_t(i));
            }
            if (intr && (i & 0xffff) == 0) {
                if (intr->cancelled())
                    throw BuildCancelled();
                intr->progress("orienting normals", 0.5 * double(i) / double(n));
            }
        }
        for (auto& a : adj) {
            std::sort(a.begin(), a.end());
            a.erase(std::unique(a.begin(), a.end()), a.end());
        }
    }
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return set.positions[a].z > set.positions[b].z;
    });
    // Whether the child's normal must flip to agree with the parent's. Nearly parallel normals:
    // the sign of their dot product (Hoppe). Nearly orthogonal ones (a sharp edge, where that
    // sign is noise): the edge's convexity must look the same from both sides, i.e. each point
    // lies on the same side of the other's tangent plane.
    auto opposes = [&](std::uint32_t i, std::uint32_t j) {
        const glm::dvec3 &ni = set.normals[i], &nj = set.normals[j];
        const double d = glm::dot(ni, nj);
        if (std::abs(d) >= 0.3)
            return d < 0.0;
        const glm::dvec3 e = set.positions[j] - set.positions[i];
        const double a = glm::dot(ni, e), b = -glm::dot(nj, e), len = glm::length(e);
        if (std::abs(a) < 0.05 * len || std::abs(b) < 0.05 * len)
            return d < 0.0;
        return (a > 0.0) != (b > 0.0);
    };
    std::vector<char> done(n, 0);
    std::size_t flipped = 0, visited = 0;
    using Item = std::pair<double, std::pair<std::uint32_t, std::uint32_t>>; // cost, (parent, child)
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    for (std::uint32_t seed : order) {
        if (done[seed])
            continue;
        if (set.normals[seed].z < 0.0) {
            set.normals[seed] = -set.normals[seed];
            ++flipped;
        }
        done[seed] = 1;
        ++visited;
        for (std::uint32_t j : adj[seed])
            heap.push({1.0 - std::abs(glm::dot(set.normals[seed], set.normals[j])), {seed, j}});
        while (!heap.empty()) {
            const Item it = heap.top();
            heap.pop();
            const std::uint32_t parent = it.second.first, child = it.second.second;
            if (done[child])
                continue;
            if (opposes(parent, child)) {
                set.normals[child] = -set.normals[child];
                ++flipped;
            }
            done[child] = 1;
            ++visited;
            for (std::uint32_t j : adj[child])
                if (!done[j])
                    heap.push({1.0 - std::abs(glm::dot(set.normals[child], set.normals[j])), {child, j}});
            if (intr && (visited & 0xffff) == 0) {
                if (intr->cancelled())
                    throw BuildCancelled();
                intr->progress("orienting normals", 0.5 + 0.5 * double(visited) / double(n));
            }
        }
    }
    if (intr)
        intr->progress("orienting normals", 1.0);
    return flipped;
}

GlobalOrientation repairGlobalOrientation(PointSet& set, Interrupter* intr)
{
    GlobalOrientation r;
    constexpr std::size_t kMinPatch = 30, kRaysPerPatch = 48, kMaxPatches = 300;
    if (set.kind != PointSet::Kind::Oriented || set.size() < kMinPatch)
        return r;
    const std::size_t n = set.size();
    const PointIndex index(set.positions);
    constexpr std::size_t kk = 11;
    // Smooth patches by region growing over the kNN graph; the median nearest-neighbour
    // distance on the way.
    std::vector<std::int32_t> label(n, -1);
    std::vector<std::vector<std::uint32_t>> patches;
    std::vector<double> nn;
    nn.reserve(n);
    {
        std::uint32_t idx[kk];
        double d2[kk];
        std::vector<std::uint32_t> queue;
        for (std::size_t seed = 0; seed < n; ++seed) {
            if (label[seed] >= 0)
                continue;
            const std::int32_t id = std::int32_t(patches.size());
            patches.emplace_back();
            auto& patch = patches.back();
            label[seed] = id;
            queue.assign(1, std::uint32_t(seed));
            while (!queue.empty()) {
                const std::uint32_t i = queue.back();
                queue.pop_back();
                patch.push_back(i);
                const std::size_t m = index.knn(set.positions[i], std::min(kk, n), idx, d2);
                if (m > 1)
                    nn.push_back(std::sqrt(d2[1]));
                for (std::size_t a = 1; a < m; ++a) {
                    const std::uint32_t j = idx[a];
                    if (label[j] < 0 && glm::dot(set.normals[i], set.normals[j]) > 0.7071) {
                        label[j] = id;
                        queue.push_back(j);
                    }
                }
            }
            if (intr && (seed & 0xffff) == 0 && intr->cancelled())
                throw BuildCancelled();
        }
    }
    r.patches = patches.size();
    std::nth_element(nn.begin(), nn.begin() + std::ptrdiff_t(nn.size() / 2), nn.end());
    const double h = nn.empty() ? 0.0 : nn[nn.size() / 2];
    if (!(h > 0.0))
        return r;
    const double rs = 2.0 * h;       // ray radius: a sheet crossed by the ray shows several points
    const double minT = 3.0 * h;     // the ray's own sheet is behind this
    const double gap = 4.0 * h;      // points farther apart than this along the ray: two crossings
    Box3 box = set.bounds();
    box.lo -= glm::dvec3(rs);
    box.hi += glm::dvec3(rs);

    std::vector<std::uint32_t> order(patches.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return patches[a].size() > patches[b].size(); });
    std::vector<std::uint32_t> test;
    for (std::uint32_t p : order)
        if (patches[p].size() >= kMinPatch && test.size() < kMaxPatches)
            test.push_back(p);
    r.tested = test.size();

    // Crossings of the ray o + t d (t > minT) with the cloud.
    auto crossings = [&](const glm::dvec3& o, const glm::dvec3& d, std::vector<PointIndex::Match>& near, std::vector<double>& ts) {
        double tEnd = 0.0; // where the ray leaves the box
        {
            double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
            for (int a = 0; a < 3; ++a) {
                if (std::abs(d[a]) < 1e-300)
                    continue;
                double ta = (box.lo[a] - o[a]) / d[a], tb = (box.hi[a] - o[a]) / d[a];
                if (ta > tb)
                    std::swap(ta, tb);
                t0 = std::max(t0, ta);
                t1 = std::min(t1, tb);
            }
            tEnd = t1 > t0 ? t1 : 0.0;
        }
        ts.clear();
        for (double t = minT; t <= tEnd + rs; t += rs) {
            index.radius(o + t * d, 1.12 * rs, near);
            for (const auto& m : near) {
                const glm::dvec3 q = set.positions[m.first] - o;
                const double tq = glm::dot(q, d);
                if (tq <= minT || glm::dot(q - tq * d, q - tq * d) > rs * rs)
                    continue;
                ts.push_back(tq);
            }
        }
        std::sort(ts.begin(), ts.end());
        int count = 0;
        for (std::size_t i = 0; i < ts.size(); ++i)
            if (i == 0 || ts[i] - ts[i - 1] > gap)
                ++count;
        return count;
    };
    std::vector<char> flip(test.size(), 0);
    parallelFor(std::int64_t(test.size()), [&](std::int64_t b, std::int64_t e) {
        std::vector<PointIndex::Match> near;
        std::vector<double> ts;
        for (std::int64_t ti = b; ti < e; ++ti) {
            const auto& patch = patches[test[std::size_t(ti)]];
            std::mt19937 rng(std::uint32_t(1234 + ti));
            std::uniform_real_distribution<double> uni(-1.0, 1.0);
            int in = 0, out = 0;
            const std::size_t rays = std::min(kRaysPerPatch, patch.size());
            for (std::size_t k = 0; k < rays; ++k) {
                const std::uint32_t i = patch[(k * patch.size()) / rays];
                const glm::dvec3 nrm = set.normals[i];
                glm::dvec3 tilt(uni(rng), uni(rng), uni(rng));
                tilt -= glm::dot(tilt, nrm) * nrm;
                const double tl = glm::length(tilt);
                const glm::dvec3 d = glm::normalize(nrm + (tl > 1e-9 ? 0.36 * tilt / tl * std::abs(uni(rng)) : glm::dvec3(0.0)));
                const glm::dvec3& p = set.positions[i];
                const int fwd = crossings(p, d, near, ts);
                const int back = crossings(p, -d, near, ts);
                (fwd % 2 == 0 ? out : in) += 1;
                (back % 2 == 1 ? out : in) += 1;
            }
            flip[std::size_t(ti)] = in >= 8 + out && double(in) >= 0.7 * double(in + out);
        }
    }, intr, "orienting normals", 1);
    std::vector<std::pair<std::size_t, glm::dvec3>> flipped;
    for (std::size_t ti = 0; ti < test.size(); ++ti) {
        if (!flip[ti])
            continue;
        glm::dvec3 mean(0.0);
        for (std::uint32_t i : patches[test[ti]]) {
            set.normals[i] = -set.normals[i];
            mean += set.normals[i];
        }
        ++r.flippedPatches;
        r.flippedPoints += patches[test[ti]].size();
        flipped.emplace_back(patches[test[ti]].size(), mean / double(patches[test[ti]].size()));
    }
    if (!flipped.empty()) {
        std::ostringstream o;
        o.precision(2);
        o << std::fixed << r.flippedPatches << " of " << r.patches << " patches (" << r.flippedPoints
          << " points) pointed inward and were flipped:";
        for (std::size_t i = 0; i < std::min<std::size_t>(flipped.size(), 6); ++i)
            o << (i ? "," : "") << ' ' << flipped[i].first << " points now facing (" << flipped[i].second.x << ' '
              << flipped[i].second.y << ' ' << flipped[i].second.z << ')';
        if (flipped.size() > 6)
            o << ", ...";
        r.summary = o.str();
    }
    return r;
}

Constraints valueConstraints(const PointSet& set)
{
    Constraints c;
    c.positions = set.positions;
    c.values = set.values;
    c.onSurface = set.size();
    return c;
}

Constraints implicitConstraints(const PointSet& set, double offset, Interrupter* intr)
{
    Constraints c;
    const std::size_t n = set.size();
    c.positions = set.positions;
    c.values.assign(n, 0.0);
    c.onSurface = n;
    const PointIndex index(set.positions);
    c.positions.reserve(3 * n);
    c.values.reserve(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        for (double side : {1.0, -1.0}) {
            double d = offset;
            for (int attempt = 0; attempt <= 6; ++attempt, d *= 0.5) {
                const glm::dvec3 q = set.positions[i] + side * d * set.normals[i];
                std::uint32_t j = 0;
                double d2 = 0;
                index.knn(q, 1, &j, &d2);
                // The nearest data point must be p itself (ties count as itself).
                if (j == i || glm::length(set.positions[j] - q) >= d * (1.0 - 1e-12)) {
                    c.positions.push_back(q);
                    c.values.push_back(side * d);
                    break;
                }
            }
        }
        if (intr && (i & 0xffff) == 0) {
            if (intr->cancelled())
                throw BuildCancelled();
            intr->progress("constraints", double(i) / double(n));
        }
    }
    if (intr)
        intr->progress("constraints", 1.0);
    return c;
}

} // namespace polyiso
