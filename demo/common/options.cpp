#include "options.h"

#include <QTextStream>

#include <cstdlib>

namespace polyiso::tool {

void parseCommandLine(QCommandLineParser& p, const QStringList& args)
{
    if (!p.parse(args))
        throw UsageError(p.errorText().toStdString());
    if (p.isSet(QStringLiteral("help"))) {
        QTextStream(stdout) << p.helpText();
        std::exit(kExitOk);
    }
}

} // namespace polyiso::tool
