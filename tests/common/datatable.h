// Qt Test data tables in one call: the columns of a table, or the rows of a one-column table.
#pragma once

#include <QString>
#include <QTest>

#include <initializer_list>
#include <utility>

namespace polyiso::test {

/// Adds the columns of a data table, one per name, of the types given in that order:
/// addColumns<QString, int, double>("field", "n", "iso").
template <typename... T, typename... Name>
void addColumns(const Name&... names)
{
    static_assert(sizeof...(T) == sizeof...(Name), "one name per column type");
    (QTest::addColumn<T>(names), ...);
}

/// A table of one column of type T: each row is a row name and its value.
template <typename T>
void addRows(const char* column, std::initializer_list<std::pair<const char*, T>> rows)
{
    QTest::addColumn<T>(column);
    for (const auto& [name, value] : rows)
        QTest::newRow(name) << value;
}

/// A table of one QString column whose rows are named by their values.
inline void addNamedRows(const char* column, std::initializer_list<const char*> values)
{
    QTest::addColumn<QString>(column);
    for (const char* v : values)
        QTest::newRow(v) << QString(v);
}

} // namespace polyiso::test
