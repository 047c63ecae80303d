// "expr:" fields: user expressions in muparser syntax over x, y, z (and r = |(x,y,z)|, pi).
// muparser's Parser is not thread-safe (Eval uses internal buffers), so every thread keeps its
// own compiled parser per expression source in a small thread_local cache.
#include "io/readers.h"

#include <muParser.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>

namespace polyiso::io {

namespace {

std::atomic<std::uint64_t> g_nextId{1};

struct Compiled {
    double x = 0, y = 0, z = 0, r = 0;
    mu::Parser parser;
};

/// Builds a parser bound to c's variables; throws mu::ParserError.
void compile(Compiled& c, const std::string& expr)
{
    c.parser.DefineVar("x", &c.x);
    c.parser.DefineVar("y", &c.y);
    c.parser.DefineVar("z", &c.z);
    c.parser.DefineVar("r", &c.r);
    c.parser.DefineConst("pi", 3.14159265358979323846);
    c.parser.SetExpr(expr);
}

std::string parserMessage(const mu::ParserError& e)
{
    std::ostringstream os;
    os << e.GetMsg();
    if (e.GetPos() >= 0)
        os << " (at position " << e.GetPos() + 1 << ")";
    return os.str();
}

class ExpressionSource : public FieldSource {
public:
    ExpressionSource(std::string expr, Box3 box) : m_expr(std::move(expr)), m_box(box), m_id(g_nextId.fetch_add(1)) {}

    double value(const glm::dvec3& p) const override
    {
        Compiled& c = local();
        c.x = p.x;
        c.y = p.y;
        c.z = p.z;
        c.r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
        try {
            return c.parser.Eval();
        } catch (const mu::ParserError& e) {
            throw InputError(description() + ": " + parserMessage(e));
        }
    }
    Box3 domain() const override { return m_box; }
    bool definedOutside() const override { return true; }
    double defaultIsovalue() const override { return 0.0; }
    std::string description() const override { return "expr:" + m_expr; }

private:
    /// This thread's parser for this source (compiled on first use; at most 4 cached).
    Compiled& local() const
    {
        struct Slot {
            std::uint64_t id;
            std::unique_ptr<Compiled> c;
        };
        thread_local std::vector<Slot> slots;
        for (Slot& s : slots)
            if (s.id == m_id)
                return *s.c;
        auto c = std::make_unique<Compiled>();
        try {
            compile(*c, m_expr);
        } catch (const mu::ParserError& e) {
            throw InputError(description() + ": " + parserMessage(e));
        }
        if (slots.size() >= 4)
            slots.erase(slots.begin());
        slots.push_back({m_id, std::move(c)});
        return *slots.back().c;
    }

    std::string m_expr;
    Box3 m_box;
    std::uint64_t m_id;
};

} // namespace

std::shared_ptr<const FieldSource> makeExpressionSource(const std::string& text, const Box3& defaultBox)
{
    std::string expr = text;
    Box3 box = defaultBox;
    const std::size_t at = text.rfind('@');
    if (at != std::string::npos) {
        expr = text.substr(0, at);
        const std::string tail = text.substr(at + 1);
        double v[6];
        const char* p = tail.c_str();
        for (int i = 0; i < 6; ++i) {
            char* end = nullptr;
            errno = 0;
            v[i] = std::strtod(p, &end);
            if (end == p || errno == ERANGE || !std::isfinite(v[i]))
                throw InputError("expr:" + text + ": the box after '@' must be six numbers X0,Y0,Z0,X1,Y1,Z1");
            p = end;
            while (*p == ' ')
                ++p;
            if (i < 5) {
                if (*p != ',')
                    throw InputError("expr:" + text + ": the box after '@' must be six numbers X0,Y0,Z0,X1,Y1,Z1");
                ++p;
            }
        }
        if (*p)
            throw InputError("expr:" + text + ": unexpected text after the box: \"" + std::string(p) + "\"");
        box.lo = glm::dvec3(v[0], v[1], v[2]);
        box.hi = glm::dvec3(v[3], v[4], v[5]);
    }
    if (!box.valid())
        throw InputError("expr:" + text + ": the box must have lo < hi on every axis");
    if (expr.find_first_not_of(" \t") == std::string::npos)
        throw InputError("expr:" + text + ": the expression is empty");
    // Compile and evaluate once here so that syntax errors and unknown names are reported now.
    auto src = std::make_shared<ExpressionSource>(expr, box);
    {
        Compiled c;
        try {
            compile(c, expr);
            c.x = box.center().x, c.y = box.center().y, c.z = box.center().z;
            c.r = glm::length(box.center());
            (void)c.parser.Eval();
            if (c.parser.GetNumResults() != 1)
                throw InputError("expr:" + text + ": the expression must give one value (it gives " +
                                 std::to_string(c.parser.GetNumResults()) + ")");
        } catch (const mu::ParserError& e) {
            throw InputError("expr:" + text + ": " + parserMessage(e));
        }
    }
    return src;
}

} // namespace polyiso::io
