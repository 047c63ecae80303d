// polyiso-bench-scattered --fidelity: is the reconstructed surface the right one?
#pragma once

namespace polyiso {

/// Runs the fidelity benchmark with the command line of polyiso-bench-scattered (argv[1] is
/// "--fidelity"). Returns the process exit status (2 for bad arguments).
int runScatteredFidelity(int argc, char** argv);

} // namespace polyiso
