// Checks that run before GDCM sees a DICOM file or decodes its pixels. Debian's GDCM is built
// with assertions, and many truncated or lying files make it (or the codecs it drives) abort,
// overflow a buffer or dereference null instead of failing; each check here turns one such
// case into a clear message. Nothing here calls GDCM.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace polyiso::io {

/// A structural walk over a whole DICOM Part 10 file (the bytes from offset 0): the file meta
/// group, every element, item and fragment inside the file and its enclosing sequence or item,
/// no tag twice in a data set, no length GDCM silently rewrites, VRs GDCM knows, nesting bounded,
/// a deflated data set inflated and walked too, and RLE frames that decode to the stated size.
/// Returns "" or the problem.
std::string dicomStructureProblem(std::vector<unsigned char> bytes);

/// What a slice's image says about its pixels (GDCM's values, from the data set it parsed).
struct DicomPixels {
    std::string transferSyntax; ///< the UID
    int rows = 0, cols = 0, bitsAllocated = 0, bitsStored = 0;
    /// The compressed fragments after the offset table (encapsulated transfer syntaxes).
    std::vector<std::pair<const unsigned char*, std::size_t>> fragments;
};

/// For an encapsulated transfer syntax: "" if GDCM's codec for it can be handed these fragments
/// (JPEG: one frame of one component whose start-of-frame matches rows, columns and bits, with
/// well-formed segments up to the scan; JPEG-LS and JPEG 2000 likewise from their SOF55 and SIZ
/// markers; RLE: checked by dicomStructureProblem), else the problem. Unsupported syntaxes
/// (JPIP, MPEG, HEVC, JP2 files) are named.
std::string dicomCodecProblem(const DicomPixels& p);

} // namespace polyiso::io
