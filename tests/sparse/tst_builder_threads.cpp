// The widget's grid builder (widget/gridbuilder: BuildWorker::run, the job's cancel flag, its
// progress reports, sparse builds and re-bricks) driven from plain std::threads, so that
// ThreadSanitizer sees every hand-off: Debian's Qt is not built with TSan and its queued
// connections synchronise through futexes TSan cannot see, which is why the widget tests
// themselves are not in the TSan run (scripts/ci-sanitizers.sh). The worker thread builds while
// this thread cancels it at the first progress report, or waits and then re-bricks; each
// outcome is checked against the same build made without threads.
#include "gridbuilder.h"

#include "sources/sources.h"

#include <QtTest>

#include <atomic>
#include <chrono>
#include <thread>

using namespace polyiso;
using namespace polyiso::widget;

namespace {

std::shared_ptr<BuildJob> tangleJob(int cells, bool sparse)
{
    auto job = std::make_shared<BuildJob>();
    job->generation = 1;
    job->open = [](Interrupter* intr) { return openSource("analytic:tangle", {}, intr); };
    job->cellsLongest = cells;
    job->sparse = sparse;
    job->isovalues = {0.0};
    job->label = QStringLiteral("analytic:tangle");
    return job;
}

/// Runs `job` on a new std::thread; `whileRunning` runs here meanwhile, then the thread joins.
template <class F>
void runOnWorker(BuildWorker& worker, const std::shared_ptr<BuildJob>& job, F whileRunning)
{
    std::thread t([&] { worker.run(job); });
    whileRunning();
    t.join();
}

} // namespace

class TestBuilderThreads : public QObject {
    Q_OBJECT

private slots:
    /// Cancelled at its first progress report, from another thread, a build (dense or sparse)
    /// ends cancelled with no grid; the next build on the same worker is whole.
    void cancelFromAnotherThread()
    {
        BuildWorker worker;
        std::atomic<int> reports{0};
        connect(&worker, &BuildWorker::progress, &worker, [&](quint64, int) { reports.fetch_add(1); }, Qt::DirectConnection);
        // Several rounds: the worker polls the flag from its own and the pool's threads at
        // times this thread does not control, so each round is another chance for TSan to
        // see the two sides of a hand-off that lacked synchronisation.
        for (int round = 0; round < 16; ++round) {
            const bool sparse = round % 2 == 1;
            auto job = tangleJob(160, sparse);
            runOnWorker(worker, job, [&] {
                const int before = reports.load();
                while (reports.load() == before)
                    std::this_thread::sleep_for(std::chrono::microseconds(100));
                job->cancel.store(true);
            });
            QVERIFY2(job->cancelled && !job->ok, qPrintable(job->error));
            QCOMPARE(job->error, QStringLiteral("Build cancelled"));
            QVERIFY(!job->built.grid && !job->sparseBuilt.grid);
        }
        auto whole = tangleJob(32, false);
        runOnWorker(worker, whole, [] {});
        QVERIFY2(whole->ok && !whole->cancelled, qPrintable(whole->error));
        QVERIFY(whole->built.grid);
    }

    /// A dense and a sparse build on the worker thread give the grids the same builds give on
    /// this thread; a re-brick of that sparse grid for another isovalue, on the worker again,
    /// gives the bricks a full sparse build for it keeps.
    void buildsAndRebricksMatchTheSameThread()
    {
        BuildWorker worker;
        auto dense = tangleJob(48, false), sparse = tangleJob(48, true);
        runOnWorker(worker, dense, [] {});
        runOnWorker(worker, sparse, [] {});
        QVERIFY2(dense->ok, qPrintable(dense->error));
        QVERIFY2(sparse->ok, qPrintable(sparse->error));
        auto denseHere = tangleJob(48, false), sparseHere = tangleJob(48, true);
        worker.run(denseHere);
        worker.run(sparseHere);
        QVERIFY(dense->built.grid->coefficients() == denseHere->built.grid->coefficients());
        QCOMPARE(sparse->sparseBuilt.grid->storedCount(), sparseHere->sparseBuilt.grid->storedCount());

        auto rebrick = tangleJob(48, true);
        rebrick->newSource = false;
        rebrick->isovalues = {60.0};
        rebrick->previousSparse = std::make_shared<const BuiltSparse>(sparse->sparseBuilt);
        auto full = tangleJob(48, true);
        full->newSource = false;
        full->isovalues = {60.0};
        std::int64_t reads = 0;
        runOnWorker(worker, rebrick, [&] {
            // This thread reads the grid the re-brick starts from while it runs (the re-brick
            // must only read it: TSan reports a write).
            for (int k = 0; k < 200; ++k)
                reads += rebrick->previousSparse->grid->storedCount();
        });
        QVERIFY(reads > 0);
        worker.run(full);
        QVERIFY2(rebrick->ok && full->ok, qPrintable(rebrick->error + full->error));
        QVERIFY(rebrick->sparseBuilt.rebrick);
        QCOMPARE(rebrick->sparseBuilt.grid->storedCount(), full->sparseBuilt.grid->storedCount());
        qInfo("stored bricks: %lld at the first isovalue, %lld after the re-brick, of %lld", (long long)sparse->sparseBuilt.grid->storedCount(),
              (long long)rebrick->sparseBuilt.grid->storedCount(), (long long)rebrick->sparseBuilt.grid->brickCount());
        QVERIFY(rebrick->sparseBuilt.grid->storedCount() != sparse->sparseBuilt.grid->storedCount());
    }
};

QTEST_GUILESS_MAIN(TestBuilderThreads)
#include "tst_builder_threads.moc"
