#include "sources/sources.h"

namespace polyiso {

FieldInput openSource(const std::string& spec, const SourceOptions& optIn, Interrupter* intr)
{
    for (const char* prefix : {"raw:", "vdb:"}) {
        if (spec.rfind(prefix, 0) != 0)
            continue;
        const std::size_t bar = spec.find('|');
        if (bar == std::string::npos || bar + 1 >= spec.size())
            throw InputError("'" + spec + "': expected " + prefix + (prefix[0] == 'r' ? "LAYOUT|PATH" : "GRID|PATH"));
        SourceOptions opt = optIn;
        const std::string arg = spec.substr(4, bar - 4), path = spec.substr(bar + 1);
        if (prefix[0] == 'r')
            opt.open.raw = parseRawLayout(arg);
        else
            opt.open.vdbGrid = arg;
        return openInput(path, opt.open);
    }
    const SourceOptions& opt = optIn;
    const bool special = spec.rfind("analytic:", 0) == 0 || spec.rfind("expr:", 0) == 0;
    if (!special && !opt.open.raw && isScatteredPath(spec))
        return openScattered(spec, opt.scattered, intr);
    return openInput(spec, opt.open);
}

} // namespace polyiso
