#include "sources/inmemory.h"

#include <cstdint>
#include <memory>
#include <utility>

namespace polyiso {

namespace {

/// A FieldSource around a user callable (thread-safety is the caller's promise).
class CallableSource : public FieldSource {
public:
    CallableSource(std::function<double(double, double, double)> f, Box3 box, std::string name)
        : m_f(std::move(f)), m_box(box), m_name(std::move(name))
    {
    }
    double value(const glm::dvec3& p) const override { return m_f(p.x, p.y, p.z); }
    Box3 domain() const override { return m_box; }
    bool definedOutside() const override { return true; }
    std::string description() const override { return m_name; }

private:
    std::function<double(double, double, double)> m_f;
    Box3 m_box;
    std::string m_name;
};

} // namespace

FieldInput callableInput(std::function<double(double, double, double)> f, const Box3& boxWS, const std::string& name)
{
    if (!f)
        throw InputError("no function given");
    if (!boxWS.valid())
        throw InputError(name + ": the box is empty or not finite");
    FieldInput in;
    in.source = std::make_shared<CallableSource>(std::move(f), boxWS, name);
    in.description = name;
    return in;
}

FieldInput volumeInput(const float* values, std::size_t count, const glm::ivec3& dims, const glm::dvec3& spacingWS,
                       const glm::dvec3& originWS)
{
    auto vol = std::make_shared<SampledField>();
    vol->grid.dims = dims;
    vol->grid.box = Box3{originWS - 0.5 * spacingWS, originWS + (glm::dvec3(dims) - 0.5) * spacingWS};
    vol->grid.validate();
    if (std::int64_t(count) != vol->grid.cellCount())
        throw InputError("the volume has " + std::to_string(count) + " values but " + std::to_string(dims.x) + "x"
                         + std::to_string(dims.y) + "x" + std::to_string(dims.z) + " needs "
                         + std::to_string(vol->grid.cellCount()));
    vol->values.assign(values, values + count);
    replaceNonFinite(*vol);
    vol->description = "volume";
    FieldInput in;
    in.volume = vol;
    in.description = "volume";
    const glm::dvec2 r = vol->valueRange();
    in.defaultIsovalue = 0.5 * (r.x + r.y);
    return in;
}

} // namespace polyiso
