// The pre-scan of an OpenVDB file (vdbscan.cpp), before OpenVDB reads any of it.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace polyiso::io {

/// What the scan found: the memory each float or double grid's tree takes once read.
struct VdbScan {
    std::map<std::string, std::int64_t> treeBytes;
    /// Bytes in memory that reading grid `name` builds (tree nodes and leaf buffers, and the
    /// largest temporary value array); -1 when the scan did not walk such a grid.
    std::int64_t treeBytesOf(const std::string& name) const
    {
        const auto it = treeBytes.find(name);
        return it == treeBytes.end() ? -1 : it->second;
    }
};

/// OpenVDB trusts the length fields of a file: a corrupt string or metadata length makes it
/// allocate and clear gigabytes before it notices, and it does not check for the end of the
/// stream while it reads a tree, so a child mask read past the end allocates thousands of nodes
/// (found by fuzz_vdb). This walks the header, the file metadata, the grid descriptors and each
/// grid's metadata of a current-format file and checks every length against the file size
/// first. Only the current layout (version >= 222, grid offsets present, as openvdb::io::File
/// writes it) is accepted. For every float and double grid it then walks the transform, the
/// tree topology and the leaf buffers the way OpenVDB 10 reads them (RootNode, InternalNode and
/// LeafNode readTopology/readBuffers, io::readCompressedValues, readData, bloscFromStream,
/// unzipFromStream): each must lie inside its grid's block of the file, every compressed chunk
/// inside the file and every uncompressed chunk of exactly the size OpenVDB will copy, and the
/// memory the tree will take (nodes, leaf buffers) is summed up, so that readVdb refuses a grid
/// over the memory limit before OpenVDB allocates any of it. A length that does not fit throws
/// InputError naming `path` and the field.
VdbScan scanVdb(const std::string& path, std::int64_t size);

} // namespace polyiso::io
