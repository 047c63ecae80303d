// LeakSanitizer suppressions built into the io tests and fuzzers (read by LSan at start-up in
// sanitizer builds; an unused function otherwise). They cover leaks inside third-party
// libraries on their error paths, which PolyIso cannot free:
//  - Teem leaks its gzip/bzip2 decoder state and an airArray when an encoded NRRD is corrupt;
//  - OpenVDB leaks tree nodes when readTopology throws on a corrupt file;
//  - GDCM's JPEG-LS codec leaks its buffers when a slice's JPEG-LS stream is corrupt, and its
//    bundled IJG decoders (libgdcmjpeg8/12/16) their memory pools when a JPEG scan is, and its
//    JPEG 2000 codec OpenJPEG's image and codec when a codestream fails to decode.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions()
{
    return "leak:_nrrdGzOpen\n"
           "leak:BZ2_bzDecompressInit\n"
           "leak:BZ2_decompress\n"
           "leak:BZ2_bzReadOpen\n"
           "leak:libteem.so\n"
           "leak:readTopology\n"
           "leak:libopenvdb.so\n"
           "leak:JPEGLSCodec\n"
           "leak:libgdcmMSFF.so\n"
           "leak:libgdcmjpeg\n"
           "leak:libopenjp2\n";
}
