#include "sources/sources.h"

namespace polyiso {

FieldInput openSource(const std::string& spec, const SourceOptions& opt, Interrupter* intr)
{
    const bool special = spec.rfind("analytic:", 0) == 0 || spec.rfind("expr:", 0) == 0;
    if (!special && !opt.open.raw && isScatteredPath(spec))
        return openScattered(spec, opt.scattered, intr);
    return openInput(spec, opt.open);
}

} // namespace polyiso
