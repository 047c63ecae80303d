#include "render/inputs.h"

#include "core/analytic.h"

namespace polyiso::tool {

FieldInput openRenderInput(const std::string& spec)
{
    const std::string prefix = "analytic:";
    if (spec.rfind(prefix, 0) != 0)
        throw InputError("cannot open '" + spec + "': expected analytic:NAME");
    std::shared_ptr<const FieldSource> src = makeAnalytic(spec.substr(prefix.size()));
    FieldInput in;
    in.defaultIsovalue = src->defaultIsovalue();
    in.description = src->description();
    in.source = std::move(src);
    return in;
}

} // namespace polyiso::tool
