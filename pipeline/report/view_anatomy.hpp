#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ingest/case_file.hpp"
#include "ingest/environment_cache.hpp"
#include "report/render_inputs.hpp"

namespace bullseye::pipeline {

// The anatomy the views show beside the plan: the slice labels (the lung, vessel and
// airway maps as bits of one map) and the lung and vessel meshes, from the
// environment cache when it holds this case's (KEY.bullseye-views), else read and
// meshed (and stored there). `stop`, when set, is polled between the steps and
// before each slab of the meshes: a stopped build throws ViewAnatomyStopped.
struct ViewAnatomyStopped : std::exception {
  const char* what() const noexcept override { return "view anatomy build stopped"; }
};
CachedViewAnatomy loadViewAnatomy(const CaseFile& case_file, const RenderInputOptions& options,
                                  std::vector<std::string>& cache_problems,
                                  const std::atomic<bool>* stop = nullptr);

// loadViewAnatomy on a background thread, started before the environment is built
// (`plan`, `demo`): reading and meshing the view anatomy is 4-6 s on a Med-RAD lung,
// and the ingest leaves about one core idle for much of its time. The thread runs in
// Linux's idle scheduling class (SCHED_IDLE; else at nice 19), and so do the threads
// it starts, so it takes a core only while the ingest and the search leave it
// unused: the search keeps its whole budget. What is left when the views are
// rendered runs on the cores then free. Memory: the slice labels (about 100 MB on
// Med-RAD) are held from the start, not from rendering.
// It waits for start() before it reads anything: `plan` calls that once the ingest
// has read its own label maps (EnvironmentBuildOptions::on_labels_read), so the two
// never read at once, which would only add their memory peaks.
// The result is exactly loadViewAnatomy's with both the volumes and the meshes.
class ViewAnatomyPrefetch {
 public:
  ViewAnatomyPrefetch(CaseFile case_file, RenderInputOptions options);
  // Stops the build after its current step and waits for it.
  ~ViewAnatomyPrefetch();
  ViewAnatomyPrefetch(const ViewAnatomyPrefetch&) = delete;
  ViewAnatomyPrefetch& operator=(const ViewAnatomyPrefetch&) = delete;

  // Lets the build begin; more calls do nothing. take() calls it too.
  void start();
  // Waits for the build; its cache problems are appended to `cache_problems`, its
  // error rethrown. Once: a second call throws std::logic_error.
  CachedViewAnatomy take(std::vector<std::string>& cache_problems);
  // What it was started with (loadRenderInputs checks they are its own).
  const CaseFile& caseFile() const { return case_file_; }
  const RenderInputOptions& options() const { return options_; }

 private:
  const CaseFile case_file_;
  const RenderInputOptions options_;
  std::atomic<bool> stop_{false};
  std::mutex start_mutex_;
  std::condition_variable start_signal_;
  bool started_ = false;
  bool taken_ = false;
  CachedViewAnatomy result_;
  std::vector<std::string> problems_;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace bullseye::pipeline
