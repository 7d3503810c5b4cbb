#pragma once

#include <QString>
#include <QWidget>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/robot/ring_buffer.hpp"

class QCustomPlot;
class QCPAxisRect;
class QCPGraph;

namespace drawerbench::robot {
struct ForceLogSample;
struct ForceLog;
}  // namespace drawerbench::robot

namespace drawerbench::widgets {

// The force plot: a live, scrolling view of a force/torque stream and a static view of a whole
// force log (core/robot/force_log.hpp), on QCustomPlot. Two stacked panels share the time axis:
// forces in N above, moments in N m below. Frame::kSensor shows Fx Fy Fz / Mx My Mz in the
// sensor frame S; Frame::kTask shows the task frame K (a drawer's frame, x_K along the opening
// axis, as the trial runner judges forces): axial = Fx_K, lateral = |(Fy_K, Fz_K)|, and
// Mx_K My_K Mz_K, with the limit lines of setLimits().
//
// Time: the samples' host_time_s, or source_time_s when the first sample after clear() has no
// host time (FT 300 recordings); the axis shows seconds since that first sample.
//
// Threads: the widget lives on the GUI thread and never blocks it. A worker pushes samples into
// feed() (non-blocking, bounded, drops the oldest when the GUI falls behind, counted); the GUI
// drains it on a 30 fps timer, which is also the only place a live redraw is requested. Live
// data older than the window plus a quarter window is dropped, so memory stays bounded however
// long the stream runs.
//
// Nothing here throws for bad files: loadForceLog() and exportImage() return the error message
// (core's InputError text, naming the file), empty on success.
class ForcePlot : public QWidget {
  Q_OBJECT

 public:
  enum class Frame { kSensor, kTask };
  Q_ENUM(Frame)
  // One curve each; graph() gives its QCPGraph (tests, styling).
  enum class Channel { kFx, kFy, kFz, kMx, kMy, kMz, kLateral, kAxial, kMxTask, kMyTask, kMzTask };
  using Feed = robot::RingBuffer<robot::ForceLogSample>;

  static constexpr int kFramesPerSecond = 30;
  static constexpr std::size_t kFeedCapacity = 100000;  // 200 s at 500 Hz between two frames

  explicit ForcePlot(QWidget* parent = nullptr);
  ~ForcePlot() override;

  // --- live data
  // GUI thread: samples in time order; drawn at the next frame. After a loaded log this clears
  // it and goes live again.
  void append(const std::vector<robot::ForceLogSample>& samples);
  // Any thread: push samples here (the queue outlives the widget, so a worker may keep it).
  std::shared_ptr<Feed> feed() const;
  // Drops every sample, marker and the loaded log; back to live, not paused.
  void clear();
  // The live window in seconds (default 10); std::invalid_argument unless finite and > 0.
  void setWindowSeconds(double seconds);
  double windowSeconds() const;

  // --- view
  void setFrame(Frame frame);
  Frame frame() const;
  // Paused: the view freezes (and can be zoomed and panned with the mouse) while samples keep
  // being collected; resume() jumps back to the live end.
  void setPaused(bool paused);
  void pause() { setPaused(true); }
  void resume() { setPaused(false); }
  bool isPaused() const;
  // Live: the last window of what is shown, values rescaled. A loaded log: all of it.
  void resetView();

  // A vertical line labelled `label` at time `t` (the samples' clock, see above). Markers are
  // also added by themselves where the samples' phase changes.
  void addPhaseMarker(double t, const QString& label);
  // Dashed lines at ±lateral_n and ±axial_n in the task-frame force panel; 0 hides one.
  // std::invalid_argument for negative or non-finite limits.
  void setLimits(double lateral_n, double axial_n);

  // --- static view
  // Reads a DrawerBench force log or an FT 300 recording (robot::read_force_log) and shows all
  // of it. Returns the error (naming the file) or an empty string; the view is unchanged on an
  // error.
  [[nodiscard]] QString loadForceLog(const QString& path);
  // Shows a log read elsewhere (e.g. in a worker).
  void showForceLog(const robot::ForceLog& log);
  bool isShowingLog() const;

  // --- export
  // The plot (not the tool bar) as .png, .pdf or .svg, chosen by the extension; width and
  // height 0 = the plot's size on screen (1200 x 700 before it was shown). Returns the error
  // (naming the file) or "".
  [[nodiscard]] QString exportImage(const QString& path, int width = 0, int height = 0);

  // --- inspection
  // Drains the feed and redraws synchronously (tests, benchmarks; the widget does it itself).
  void updateNow();
  std::size_t heldSamples() const;        // samples kept (live: within window + margin)
  std::uint64_t receivedSamples() const;  // since clear()
  std::uint64_t droppedFromFeed() const;  // the feed was full: the GUI fell behind
  double latestTime() const;              // plot time of the newest sample, s (0 when none)
  int phaseMarkerCount() const;
  QString statusText() const;  // the tool bar's status line
  QCustomPlot* customPlot() const;
  QCPAxisRect* forceRect() const;
  QCPAxisRect* momentRect() const;
  QCPGraph* graph(Channel channel) const;

 Q_SIGNALS:
  void pausedChanged(bool paused);
  void frameChanged(drawerbench::widgets::ForcePlot::Frame frame);

 protected:
  void changeEvent(QEvent* event) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drawerbench::widgets
