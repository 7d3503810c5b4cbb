#include "widgets/force_plot.hpp"

#include <qcustomplot.h>

#include <QButtonGroup>
#include <QDir>
#include <QEvent>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QSvgGenerator>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/common/input_error.hpp"
#include "core/robot/force_log.hpp"

namespace drawerbench::widgets {
namespace {

constexpr int kChannels = 11;
constexpr int kSensorChannels = 6;
// Live data is kept for the window plus this fraction of it (room to pan a little when paused).
constexpr double kMarginFraction = 0.25;
constexpr int kDefaultExportWidth = 1200;
constexpr int kDefaultExportHeight = 700;

struct ChannelInfo {
  const char* name;
  bool force_panel;  // else the moment panel
  bool task;         // Frame::kTask, else Frame::kSensor
};

// In Channel's order.
constexpr std::array<ChannelInfo, kChannels> kInfo = {{
    {"Fx", true, false},
    {"Fy", true, false},
    {"Fz", true, false},
    {"Mx", false, false},
    {"My", false, false},
    {"Mz", false, false},
    {"lateral |(Fy, Fz)|", true, true},
    {"axial Fx", true, true},
    {"Mx", false, true},
    {"My", false, true},
    {"Mz", false, true},
}};

// x, y, z in red, green, blue (as every robotics tool draws axes); lateral and axial apart.
// Lighter tints on a dark background.
QColor channel_colour(int channel, bool dark) {
  static const std::array<QColor, 5> light = {QColor(0xd6, 0x27, 0x28), QColor(0x2c, 0x9a, 0x2c),
                                              QColor(0x1f, 0x6f, 0xc4), QColor(0xe0, 0x6c, 0x00),
                                              QColor(0x6a, 0x3d, 0xc8)};
  static const std::array<QColor, 5> on_dark = {QColor(0xff, 0x6b, 0x6b), QColor(0x69, 0xdb, 0x7c),
                                                QColor(0x4d, 0xab, 0xf7), QColor(0xff, 0xa9, 0x4d),
                                                QColor(0xb1, 0x97, 0xfc)};
  int index = 0;
  switch (static_cast<ForcePlot::Channel>(channel)) {
    case ForcePlot::Channel::kFx:
    case ForcePlot::Channel::kMx:
    case ForcePlot::Channel::kMxTask:
      index = 0;
      break;
    case ForcePlot::Channel::kFy:
    case ForcePlot::Channel::kMy:
    case ForcePlot::Channel::kMyTask:
      index = 1;
      break;
    case ForcePlot::Channel::kFz:
    case ForcePlot::Channel::kMz:
    case ForcePlot::Channel::kMzTask:
      index = 2;
      break;
    case ForcePlot::Channel::kLateral:
      index = 3;
      break;
    case ForcePlot::Channel::kAxial:
      index = 4;
      break;
  }
  return dark ? on_dark[index] : light[index];
}

// a·(1 - t) + b·t per channel.
QColor blend(const QColor& a, const QColor& b, double t) {
  auto mix = [t](int x, int y) { return static_cast<int>(std::lround(x * (1.0 - t) + y * t)); };
  return QColor(mix(a.red(), b.red()), mix(a.green(), b.green()), mix(a.blue(), b.blue()));
}

QString error_text(const QString& path, const std::string& problem, const std::string& fix) {
  return QString::fromStdString(InputError(path.toStdString(), "", problem, fix).what());
}

// One sample as plotted: x in s since the first sample; the task values are lateral, axial,
// Mx_K, My_K, Mz_K.
struct Point {
  double x = 0.0;
  std::array<double, kSensorChannels> sensor{};
  bool has_task = false;
  std::array<double, kChannels - kSensorChannels> task{};
};

}  // namespace

struct ForcePlot::Impl {
  ForcePlot* self = nullptr;
  QCustomPlot* plot = nullptr;
  QCPTextElement* title = nullptr;
  QCPAxisRect* force_rect = nullptr;
  QCPAxisRect* moment_rect = nullptr;
  QCPLegend* force_legend = nullptr;
  QCPLegend* moment_legend = nullptr;
  std::array<QCPGraph*, kChannels> graphs{};
  QCPItemText* note = nullptr;  // "waiting for samples", "no task-frame data"

  struct Limit {
    double value_n = 0.0;
    QCPItemStraightLine* plus = nullptr;
    QCPItemStraightLine* minus = nullptr;
    QCPItemText* label = nullptr;
  };
  std::array<Limit, 2> limits;  // lateral, axial

  struct Marker {
    double x = 0.0;
    int row = 0;
    QCPItemStraightLine* force_line = nullptr;
    QCPItemStraightLine* moment_line = nullptr;
    QCPItemText* text = nullptr;
  };
  std::deque<Marker> markers;

  QToolButton* sensor_button = nullptr;
  QToolButton* task_button = nullptr;
  QToolButton* pause_button = nullptr;
  QToolButton* reset_button = nullptr;
  QLabel* status = nullptr;
  QTimer* timer = nullptr;

  std::shared_ptr<Feed> feed = std::make_shared<Feed>(kFeedCapacity);

  std::deque<Point> points;
  std::uint64_t first_seq = 0;    // sequence number of points.front()
  std::uint64_t plotted_seq = 0;  // points before this one are in the graphs
  bool last_plotted_had_task = false;
  std::uint64_t received = 0;
  bool have_origin = false;
  bool have_clock = false;
  bool host_clock = true;  // x from host_time_s, else source_time_s
  double origin = 0.0;
  std::string last_phase;
  double marker_span_s = 10.0;  // for staggering labels that would overlap

  double window_s = 10.0;
  Frame frame = Frame::kSensor;
  bool paused = false;
  bool live = true;            // false: a loaded log
  bool dirty = true;           // the view must be redrawn
  bool new_data = false;       // samples arrived since the last frame
  bool follow_pending = true;  // the next live frame sets the ranges
  QString log_title;
  QString log_status;

  void build_ui();
  void build_plot();
  void apply_style();
  void style_marker(Marker& m);
  void apply_frame();
  void apply_interactions();

  void add_sample(const robot::ForceLogSample& s);
  void add_marker(double x, const QString& label);
  void remove_marker_items(Marker& m);
  void reset_data();

  void rebuild_graphs();
  void plot_new_points();
  void prune();
  void follow();
  void autoscale_values(bool hysteresis);
  void update_limits();
  void update_note();
  void update_texts();
  void frame_tick(QCustomPlot::RefreshPriority priority);

  double latest_x() const { return points.empty() ? 0.0 : points.back().x; }
  bool has_task_data() const {
    return std::any_of(points.begin(), points.end(), [](const Point& p) { return p.has_task; });
  }
  double rate_hz() const;
};

void ForcePlot::Impl::build_ui() {
  auto* layout = new QVBoxLayout(self);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(2);

  auto* bar = new QHBoxLayout;
  bar->setContentsMargins(4, 2, 4, 0);
  auto make_button = [&](const QString& text, const QString& tip, bool checkable) {
    auto* b = new QToolButton(self);
    b->setText(text);
    b->setToolTip(tip);
    b->setCheckable(checkable);
    bar->addWidget(b);
    return b;
  };
  sensor_button =
      make_button(tr("Sensor frame S"), tr("Fx Fy Fz, Mx My Mz as the sensor measures them"), true);
  task_button = make_button(
      tr("Task frame K"),
      tr("Lateral and axial force in the task frame (a drawer's frame), with the limits"), true);
  auto* group = new QButtonGroup(self);
  group->setExclusive(true);
  group->addButton(sensor_button);
  group->addButton(task_button);
  sensor_button->setChecked(true);
  bar->addSpacing(12);
  pause_button = make_button(
      tr("Pause"),
      tr("Freeze the view (samples keep being collected); then drag to pan and wheel to zoom"),
      true);
  reset_button =
      make_button(tr("Reset view"), tr("Back to the last window (live) or the whole log"), false);
  bar->addSpacing(12);
  status = new QLabel(self);
  status->setTextInteractionFlags(Qt::TextSelectableByMouse);
  bar->addWidget(status, 1);
  layout->addLayout(bar);

  plot = new QCustomPlot(self);
  plot->setMinimumSize(320, 200);
  layout->addWidget(plot, 1);

  QObject::connect(sensor_button, &QToolButton::clicked, self,
                   [this] { self->setFrame(Frame::kSensor); });
  QObject::connect(task_button, &QToolButton::clicked, self,
                   [this] { self->setFrame(Frame::kTask); });
  QObject::connect(pause_button, &QToolButton::toggled, self,
                   [this](bool on) { self->setPaused(on); });
  QObject::connect(reset_button, &QToolButton::clicked, self, [this] { self->resetView(); });

  timer = new QTimer(self);
  timer->setInterval(1000 / kFramesPerSecond);
  QObject::connect(timer, &QTimer::timeout, self,
                   [this] { frame_tick(QCustomPlot::rpQueuedReplot); });
  timer->start();
}

void ForcePlot::Impl::build_plot() {
  plot->setAutoAddPlottableToLegend(false);
  plot->setNoAntialiasingOnDrag(true);

  // Layout: title; the force panel (the default axis rect); the moment panel. Both panels share
  // the time axis and their left and right margins.
  plot->plotLayout()->insertRow(0);
  title = new QCPTextElement(plot, QString());
  QFont title_font = self->font();
  title_font.setBold(true);
  title->setFont(title_font);
  plot->plotLayout()->addElement(0, 0, title);

  force_rect = plot->axisRect(0);
  moment_rect = new QCPAxisRect(plot);
  plot->plotLayout()->addElement(2, 0, moment_rect);
  plot->plotLayout()->setRowStretchFactor(1, 3.0);
  plot->plotLayout()->setRowStretchFactor(2, 2.0);
  plot->plotLayout()->setRowSpacing(0);

  auto* margins = new QCPMarginGroup(plot);
  for (QCPAxisRect* rect : {force_rect, moment_rect}) {
    rect->setupFullAxesBox(true);
    rect->setMarginGroup(QCP::msLeft | QCP::msRight, margins);
    rect->axis(QCPAxis::atBottom)->setRange(0.0, window_s);
    rect->setRangeDrag(Qt::Horizontal | Qt::Vertical);
    rect->setRangeZoom(Qt::Horizontal | Qt::Vertical);
  }
  // The force panel's time axis carries no labels: the moment panel's does.
  force_rect->axis(QCPAxis::atBottom)->setTickLabels(false);
  force_rect->setAutoMargins(QCP::msLeft | QCP::msRight | QCP::msTop);
  force_rect->setMargins(QMargins(0, 0, 0, 4));
  moment_rect->setAutoMargins(QCP::msLeft | QCP::msRight | QCP::msBottom);
  moment_rect->setMargins(QMargins(0, 4, 0, 0));
  moment_rect->axis(QCPAxis::atBottom)->setLabel(tr("time [s]"));
  QCPAxis* force_x = force_rect->axis(QCPAxis::atBottom);
  QCPAxis* moment_x = moment_rect->axis(QCPAxis::atBottom);
  QObject::connect(force_x, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), moment_x,
                   qOverload<const QCPRange&>(&QCPAxis::setRange));
  QObject::connect(moment_x, qOverload<const QCPRange&>(&QCPAxis::rangeChanged), force_x,
                   qOverload<const QCPRange&>(&QCPAxis::setRange));
  force_rect->axis(QCPAxis::atLeft)->setRange(-1.0, 1.0);
  moment_rect->axis(QCPAxis::atLeft)->setRange(-0.1, 0.1);

  // Legends inside the panels, top left (the live end is on the right), one row each.
  force_legend = plot->legend;
  moment_legend = new QCPLegend;
  moment_rect->insetLayout()->addElement(moment_legend, Qt::AlignTop | Qt::AlignLeft);
  moment_legend->setLayer(QStringLiteral("legend"));
  force_rect->insetLayout()->setInsetAlignment(0, Qt::AlignTop | Qt::AlignLeft);
  for (QCPLegend* legend : {force_legend, moment_legend}) {
    legend->setVisible(true);
    legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
    legend->setWrap(6);
    legend->setRowSpacing(0);
    legend->setColumnSpacing(8);
    legend->setMargins(QMargins(5, 2, 5, 2));
  }

  for (int c = 0; c < kChannels; ++c) {
    QCPAxisRect* rect = kInfo[c].force_panel ? force_rect : moment_rect;
    QCPGraph* g = plot->addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
    g->setName(QString::fromUtf8(kInfo[c].name));
    g->setAdaptiveSampling(true);
    graphs[c] = g;
  }

  note = new QCPItemText(plot);
  note->setClipAxisRect(force_rect);
  note->position->setAxisRect(force_rect);
  note->position->setType(QCPItemPosition::ptAxisRectRatio);
  note->position->setCoords(0.5, 0.5);
  note->setPositionAlignment(Qt::AlignCenter);

  for (Limit& limit : limits) {
    limit.plus = new QCPItemStraightLine(plot);
    limit.minus = new QCPItemStraightLine(plot);
    limit.label = new QCPItemText(plot);
    for (QCPAbstractItem* item :
         std::initializer_list<QCPAbstractItem*>{limit.plus, limit.minus, limit.label}) {
      item->setClipAxisRect(force_rect);
      item->setVisible(false);
    }
    for (QCPItemPosition* p :
         {limit.plus->point1, limit.plus->point2, limit.minus->point1, limit.minus->point2}) {
      p->setAxes(force_x, force_rect->axis(QCPAxis::atLeft));
    }
    limit.label->position->setAxes(force_x, force_rect->axis(QCPAxis::atLeft));
    limit.label->position->setAxisRect(force_rect);
    limit.label->position->setTypeX(QCPItemPosition::ptAxisRectRatio);
    limit.label->position->setTypeY(QCPItemPosition::ptPlotCoords);
    limit.label->setPositionAlignment(Qt::AlignRight | Qt::AlignBottom);
  }
}

void ForcePlot::Impl::apply_style() {
  const QPalette pal = self->palette();
  const QColor bg = pal.color(QPalette::Base);
  const QColor fg = pal.color(QPalette::Text);
  const bool dark = bg.lightness() < 128;
  const QColor axis = blend(fg, bg, 0.35);
  const QColor grid = blend(fg, bg, 0.82);
  const QColor subgrid = blend(fg, bg, 0.92);

  plot->setBackground(QBrush(bg));
  title->setTextColor(fg);
  for (QCPAxisRect* rect : {force_rect, moment_rect}) {
    rect->setBackground(QBrush(bg));
    for (QCPAxis* a : rect->axes()) {
      a->setBasePen(QPen(axis, 1));
      a->setTickPen(QPen(axis, 1));
      a->setSubTickPen(QPen(axis, 1));
      a->setTickLabelColor(fg);
      a->setLabelColor(fg);
      a->grid()->setPen(QPen(grid, 1, Qt::SolidLine));
      a->grid()->setSubGridPen(QPen(subgrid, 1, Qt::DotLine));
      a->grid()->setZeroLinePen(QPen(blend(fg, bg, 0.6), 1, Qt::SolidLine));
      a->grid()->setSubGridVisible(a->axisType() == QCPAxis::atBottom ||
                                   a->axisType() == QCPAxis::atLeft);
    }
  }
  QColor legend_bg = bg;
  legend_bg.setAlpha(215);
  for (QCPLegend* legend : {force_legend, moment_legend}) {
    legend->setBrush(QBrush(legend_bg));
    legend->setBorderPen(QPen(blend(fg, bg, 0.7), 1));
    legend->setTextColor(fg);
  }
  for (int c = 0; c < kChannels; ++c) {
    // Width 1: a wider pen goes through QPainter's stroker, 50 times slower on 30 000 noisy
    // points (docs/benchmarks.md, "Force plot").
    graphs[c]->setPen(QPen(channel_colour(c, dark), 1));
  }
  note->setColor(blend(fg, bg, 0.35));

  for (Marker& m : markers) style_marker(m);
  for (std::size_t k = 0; k < limits.size(); ++k) {
    const QColor colour =
        channel_colour(static_cast<int>(k == 0 ? Channel::kLateral : Channel::kAxial), dark);
    QPen pen(colour, 1.2, Qt::DashLine);
    limits[k].plus->setPen(pen);
    limits[k].minus->setPen(pen);
    limits[k].label->setColor(colour);
  }
}

void ForcePlot::Impl::style_marker(Marker& m) {
  const QPalette pal = self->palette();
  const QColor bg = pal.color(QPalette::Base);
  const QColor fg = pal.color(QPalette::Text);
  QColor label_bg = bg;
  label_bg.setAlpha(225);
  const QPen pen(blend(fg, bg, 0.45), 1, Qt::SolidLine);
  m.force_line->setPen(pen);
  m.moment_line->setPen(pen);
  m.text->setColor(fg);
  m.text->setBrush(QBrush(label_bg));
  m.text->setPen(QPen(blend(fg, bg, 0.6), 1));
}

void ForcePlot::Impl::apply_frame() {
  const bool task = frame == Frame::kTask;
  force_legend->clearItems();
  moment_legend->clearItems();
  for (int c = 0; c < kChannels; ++c) {
    const bool visible = kInfo[c].task == task;
    graphs[c]->setVisible(visible);
    if (visible) graphs[c]->addToLegend(kInfo[c].force_panel ? force_legend : moment_legend);
  }
  force_rect->axis(QCPAxis::atLeft)
      ->setLabel(task ? tr("force, task frame K [N]") : tr("force, sensor frame S [N]"));
  moment_rect->axis(QCPAxis::atLeft)
      ->setLabel(task ? tr("moment, K [N·m]") : tr("moment, S [N·m]"));
  sensor_button->setChecked(!task);
  task_button->setChecked(task);
  update_limits();
  update_note();
}

void ForcePlot::Impl::apply_interactions() {
  const bool interactive = !live || paused;
  plot->setInteractions(interactive ? QCP::Interactions(QCP::iRangeDrag | QCP::iRangeZoom)
                                    : QCP::Interactions());
  // Scrolling curves are drawn without antialiasing (a third less time per frame); a still
  // view and exports are antialiased.
  plot->setNotAntialiasedElements(interactive ? QCP::aeNone : QCP::aePlottables);
  pause_button->setEnabled(live);
  {
    const QSignalBlocker block(pause_button);
    pause_button->setChecked(live && paused);
  }
  pause_button->setText(live && paused ? tr("Resume") : tr("Pause"));
}

void ForcePlot::Impl::add_sample(const robot::ForceLogSample& s) {
  if (!have_clock) {
    host_clock = s.host_time_s != 0.0;
    have_clock = true;
  }
  const double t = host_clock ? s.host_time_s : s.source_time_s;
  if (!have_origin) {
    origin = t;
    have_origin = true;
  }
  Point p;
  p.x = t - origin;
  p.sensor = s.wrench_sensor;
  if (s.wrench_task) {
    const robot::Wrench& w = *s.wrench_task;
    // As the trial runner judges forces: x_K is the opening axis.
    p.has_task = true;
    p.task = {std::hypot(w[1], w[2]), w[0], w[3], w[4], w[5]};
  }
  points.push_back(p);
  ++received;
  if (!s.phase.empty() && s.phase != last_phase) add_marker(p.x, QString::fromStdString(s.phase));
  last_phase = s.phase;
  new_data = true;
}

void ForcePlot::Impl::add_marker(double x, const QString& label) {
  Marker m;
  m.x = x;
  // Labels closer than 8 % of the span share no row (up to three rows, from the bottom up).
  if (!markers.empty() && x - markers.back().x < 0.08 * marker_span_s)
    m.row = (markers.back().row + 1) % 3;
  QCPAxis* fx = force_rect->axis(QCPAxis::atBottom);
  QCPAxis* fy = force_rect->axis(QCPAxis::atLeft);
  QCPAxis* mx = moment_rect->axis(QCPAxis::atBottom);
  QCPAxis* my = moment_rect->axis(QCPAxis::atLeft);
  auto vertical = [&](QCPAxisRect* rect, QCPAxis* kx, QCPAxis* ky) {
    auto* line = new QCPItemStraightLine(plot);
    line->setClipAxisRect(rect);
    line->point1->setAxes(kx, ky);
    line->point2->setAxes(kx, ky);
    line->point1->setCoords(x, 0.0);
    line->point2->setCoords(x, 1.0);
    return line;
  };
  m.force_line = vertical(force_rect, fx, fy);
  m.moment_line = vertical(moment_rect, mx, my);
  m.text = new QCPItemText(plot);
  m.text->setClipAxisRect(force_rect);
  m.text->position->setAxes(fx, fy);
  m.text->position->setAxisRect(force_rect);
  m.text->position->setTypeX(QCPItemPosition::ptPlotCoords);
  m.text->position->setTypeY(QCPItemPosition::ptAxisRectRatio);
  m.text->position->setCoords(x, 1.0 - 0.085 * m.row);
  m.text->setPositionAlignment(Qt::AlignLeft | Qt::AlignBottom);
  m.text->setPadding(QMargins(3, 1, 3, 1));
  m.text->setText(label);
  style_marker(m);
  markers.push_back(m);
  dirty = true;
}

void ForcePlot::Impl::remove_marker_items(Marker& m) {
  plot->removeItem(m.force_line);
  plot->removeItem(m.moment_line);
  plot->removeItem(m.text);
}

void ForcePlot::Impl::reset_data() {
  points.clear();
  first_seq = 0;
  plotted_seq = 0;
  last_plotted_had_task = false;
  received = 0;
  have_origin = false;
  have_clock = false;
  last_phase.clear();
  for (Marker& m : markers) remove_marker_items(m);
  markers.clear();
  for (QCPGraph* g : graphs) g->data()->clear();
  follow_pending = true;
  dirty = true;
}

void ForcePlot::Impl::rebuild_graphs() {
  QVector<QCPGraphData> data;
  data.reserve(static_cast<qsizetype>(points.size()));
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (int c = 0; c < kChannels; ++c) {
    data.clear();
    bool had_task = false;
    for (const Point& p : points) {
      if (c < kSensorChannels) {
        data.append(QCPGraphData(p.x, p.sensor[c]));
      } else if (p.has_task) {
        data.append(QCPGraphData(p.x, p.task[c - kSensorChannels]));
      } else if (had_task) {
        data.append(QCPGraphData(p.x, nan));  // a gap, not a line across it
      }
      had_task = p.has_task;
    }
    graphs[c]->data()->set(data, true);
  }
  last_plotted_had_task = !points.empty() && points.back().has_task;
  plotted_seq = first_seq + points.size();
}

void ForcePlot::Impl::plot_new_points() {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const std::uint64_t end = first_seq + points.size();
  for (std::uint64_t seq = std::max(plotted_seq, first_seq); seq < end; ++seq) {
    const Point& p = points[static_cast<std::size_t>(seq - first_seq)];
    for (int c = 0; c < kSensorChannels; ++c) graphs[c]->addData(p.x, p.sensor[c]);
    if (p.has_task || last_plotted_had_task) {
      for (int c = kSensorChannels; c < kChannels; ++c)
        graphs[c]->addData(p.x, p.has_task ? p.task[c - kSensorChannels] : nan);
    }
    last_plotted_had_task = p.has_task;
  }
  plotted_seq = end;
}

void ForcePlot::Impl::prune() {
  if (!live || points.empty()) return;
  const double cutoff = latest_x() - window_s * (1.0 + kMarginFraction);
  while (!points.empty() && points.front().x < cutoff) {
    points.pop_front();
    ++first_seq;
  }
  if (paused) return;  // the frozen view keeps what it shows until resume()
  for (QCPGraph* g : graphs) g->data()->removeBefore(cutoff);
  while (!markers.empty() && markers.front().x < cutoff) {
    remove_marker_items(markers.front());
    markers.pop_front();
  }
}

void ForcePlot::Impl::follow() {
  const double upper = std::max(window_s, latest_x());
  force_rect->axis(QCPAxis::atBottom)->setRange(upper - window_s, upper);
}

// Fits the value axes to the visible curves in the visible time range (plus the limits in the
// task frame). With hysteresis an axis only grows at once; it shrinks when the data fills less
// than 40 % of it, so noise does not make the axes jump every frame.
void ForcePlot::Impl::autoscale_values(bool hysteresis) {
  const QCPRange keys = force_rect->axis(QCPAxis::atBottom)->range();
  for (const bool force_panel : {true, false}) {
    QCPRange needed;
    bool found_any = false;
    for (int c = 0; c < kChannels; ++c) {
      if (kInfo[c].force_panel != force_panel || !graphs[c]->visible()) continue;
      bool found = false;
      const QCPRange r = graphs[c]->getValueRange(found, QCP::sdBoth, keys);
      if (!found) continue;
      needed = found_any
                   ? QCPRange(std::min(needed.lower, r.lower), std::max(needed.upper, r.upper))
                   : r;
      found_any = true;
    }
    if (force_panel && frame == Frame::kTask) {
      for (const Limit& limit : limits) {
        if (limit.value_n <= 0.0) continue;
        needed = found_any ? QCPRange(std::min(needed.lower, -limit.value_n),
                                      std::max(needed.upper, limit.value_n))
                           : QCPRange(-limit.value_n, limit.value_n);
        found_any = true;
      }
    }
    const double min_span = force_panel ? 2.0 : 0.2;  // N, N m
    if (!found_any) needed = QCPRange(-min_span / 2, min_span / 2);
    if (needed.size() < min_span) {
      const double centre = needed.center();
      needed = QCPRange(centre - min_span / 2, centre + min_span / 2);
    }
    // Room above the curves for the legend, below them for the phase labels.
    needed = QCPRange(needed.lower - (force_panel ? 0.12 : 0.06) * needed.size(),
                      needed.upper + 0.22 * needed.size());
    QCPAxis* axis = (force_panel ? force_rect : moment_rect)->axis(QCPAxis::atLeft);
    const QCPRange current = axis->range();
    const bool fits = current.lower <= needed.lower && needed.upper <= current.upper;
    if (hysteresis && fits && needed.size() > 0.4 * current.size()) continue;
    axis->setRange(needed);
  }
}

void ForcePlot::Impl::update_limits() {
  const bool task = frame == Frame::kTask;
  const QStringList names = {tr("lateral limit"), tr("axial limit")};
  for (std::size_t k = 0; k < limits.size(); ++k) {
    Limit& limit = limits[k];
    const bool visible = task && limit.value_n > 0.0;
    limit.plus->setVisible(visible);
    limit.minus->setVisible(visible);
    limit.label->setVisible(visible);
    if (!visible) continue;
    limit.plus->point1->setCoords(0.0, limit.value_n);
    limit.plus->point2->setCoords(1.0, limit.value_n);
    limit.minus->point1->setCoords(0.0, -limit.value_n);
    limit.minus->point2->setCoords(1.0, -limit.value_n);
    // Both labels above their + line, at the right; the axial one further left if they meet.
    limit.label->position->setCoords(k == 0 ? 0.995 : 0.80, limit.value_n);
    limit.label->setText(
        QStringLiteral("%1 ±%2 N").arg(names[static_cast<int>(k)]).arg(limit.value_n, 0, 'g', 4));
  }
}

void ForcePlot::Impl::update_note() {
  QString text;
  if (points.empty()) {
    text = live ? tr("waiting for samples…") : tr("the log has no samples");
  } else if (frame == Frame::kTask && !has_task_data()) {
    text = live ? tr("no task-frame values in these samples (no task frame set)")
                : tr("this log has no task-frame columns (FT 300 recordings hold the sensor "
                     "wrench only): use the sensor frame");
  }
  note->setText(text);
  note->setVisible(!text.isEmpty());
}

double ForcePlot::Impl::rate_hz() const {
  if (points.size() < 2) return 0.0;
  const double newest = points.back().x;
  const double from = std::max(points.front().x, newest - 1.0);
  if (newest - from <= 0.0) return 0.0;
  const auto first = std::lower_bound(points.begin(), points.end(), from,
                                      [](const Point& p, double x) { return p.x < x; });
  return static_cast<double>(std::distance(first, points.end()) - 1) / (newest - from);
}

void ForcePlot::Impl::update_texts() {
  const QLocale locale;
  const QString frame_name = frame == Frame::kTask ? tr("task frame K") : tr("sensor frame S");
  QString status_text;
  if (!live) {
    title->setText(log_title + QStringLiteral(" — ") + frame_name);
    status_text = log_status;
  } else {
    title->setText(
        tr("Force/torque, %1 (live, %2 s window)").arg(frame_name).arg(window_s, 0, 'g', 4));
    status_text = paused ? tr("paused (drag to pan, wheel to zoom) · collecting, %1 samples held")
                               .arg(locale.toString(static_cast<qulonglong>(points.size())))
                         : tr("live · %1 Hz · %2 samples held")
                               .arg(rate_hz(), 0, 'f', 0)
                               .arg(locale.toString(static_cast<qulonglong>(points.size())));
    const std::uint64_t dropped = feed->dropped();
    if (dropped > 0)
      status_text += tr(" · %1 dropped (the GUI fell behind)")
                         .arg(locale.toString(static_cast<qulonglong>(dropped)));
  }
  if (status->text() != status_text) status->setText(status_text);
}

void ForcePlot::Impl::frame_tick(QCustomPlot::RefreshPriority priority) {
  const std::vector<robot::ForceLogSample> batch = feed->take_all();
  if (live) {
    for (const robot::ForceLogSample& s : batch) add_sample(s);
  }
  // (A shown log ignores live samples; clear() goes live again.)
  if (live && (new_data || follow_pending)) {
    prune();
    if (!paused) {  // paused: only collect; the view is redrawn when it changes
      plot_new_points();
      follow();
      autoscale_values(!follow_pending);
      follow_pending = false;
      dirty = true;
    }
  }
  if (new_data) {
    new_data = false;
    update_texts();
  }
  if (!dirty) return;
  dirty = false;
  update_note();
  update_texts();
  plot->replot(priority);
}

ForcePlot::ForcePlot(QWidget* parent) : QWidget(parent), impl_(std::make_unique<Impl>()) {
  impl_->self = this;
  impl_->build_ui();
  impl_->build_plot();
  impl_->apply_style();
  impl_->apply_frame();
  impl_->apply_interactions();
  impl_->update_texts();
}

ForcePlot::~ForcePlot() = default;

void ForcePlot::append(const std::vector<robot::ForceLogSample>& samples) {
  if (!impl_->live) return;  // a shown log ignores live samples
  for (const robot::ForceLogSample& s : samples) impl_->add_sample(s);
}

std::shared_ptr<ForcePlot::Feed> ForcePlot::feed() const { return impl_->feed; }

void ForcePlot::clear() {
  impl_->feed->clear();
  impl_->reset_data();
  impl_->live = true;
  impl_->paused = false;
  impl_->marker_span_s = impl_->window_s;
  impl_->log_title.clear();
  impl_->log_status.clear();
  impl_->status->setToolTip(QString());
  impl_->force_rect->axis(QCPAxis::atBottom)->setRange(0.0, impl_->window_s);
  impl_->apply_interactions();
  impl_->update_note();
}

void ForcePlot::setWindowSeconds(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0.0)
    throw std::invalid_argument("ForcePlot::setWindowSeconds: the window must be > 0 s, got " +
                                std::to_string(seconds));
  impl_->window_s = seconds;
  if (impl_->live) impl_->marker_span_s = seconds;
  impl_->follow_pending = true;
  impl_->dirty = true;
}

double ForcePlot::windowSeconds() const { return impl_->window_s; }

void ForcePlot::setFrame(Frame frame) {
  if (frame == impl_->frame) {
    impl_->apply_frame();  // keeps the buttons in step after a click on the checked one
    return;
  }
  impl_->frame = frame;
  impl_->apply_frame();
  impl_->autoscale_values(false);
  impl_->dirty = true;
  Q_EMIT frameChanged(frame);
}

ForcePlot::Frame ForcePlot::frame() const { return impl_->frame; }

void ForcePlot::setPaused(bool paused) {
  if (!impl_->live || paused == impl_->paused) {
    impl_->apply_interactions();
    return;
  }
  impl_->paused = paused;
  if (!paused) {
    impl_->rebuild_graphs();
    impl_->prune();
    impl_->follow_pending = true;
  }
  impl_->apply_interactions();
  impl_->dirty = true;
  Q_EMIT pausedChanged(paused);
}

bool ForcePlot::isPaused() const { return impl_->paused; }

void ForcePlot::resetView() {
  Impl& d = *impl_;
  QCPAxis* x = d.force_rect->axis(QCPAxis::atBottom);
  if (!d.live) {
    bool found = false;
    const QCPRange keys = d.graphs[0]->getKeyRange(found);
    x->setRange(found && keys.size() > 0.0 ? keys : QCPRange(0.0, d.window_s));
  } else if (d.paused) {
    // The last window of what the frozen view holds.
    bool found = false;
    const QCPRange keys = d.graphs[0]->getKeyRange(found);
    const double upper = std::max(d.window_s, found ? keys.upper : 0.0);
    x->setRange(upper - d.window_s, upper);
  } else {
    d.follow();
  }
  d.autoscale_values(false);
  d.dirty = true;
  d.plot->replot(QCustomPlot::rpQueuedReplot);
}

void ForcePlot::addPhaseMarker(double t, const QString& label) {
  Impl& d = *impl_;
  if (!std::isfinite(t))
    throw std::invalid_argument("ForcePlot::addPhaseMarker: the time is not finite");
  if (!d.have_origin) {
    d.origin = t;
    d.have_origin = true;
  }
  d.add_marker(t - d.origin, label);
}

void ForcePlot::setLimits(double lateral_n, double axial_n) {
  for (const double v : {lateral_n, axial_n}) {
    if (!std::isfinite(v) || v < 0.0)
      throw std::invalid_argument("ForcePlot::setLimits: limits must be finite and >= 0 N, got " +
                                  std::to_string(v));
  }
  impl_->limits[0].value_n = lateral_n;
  impl_->limits[1].value_n = axial_n;
  impl_->update_limits();
  if (impl_->frame == Frame::kTask && (!impl_->live || !impl_->paused))
    impl_->autoscale_values(false);
  impl_->dirty = true;
}

QString ForcePlot::loadForceLog(const QString& path) {
  robot::ForceLog log;
  try {
    log = robot::read_force_log(path.toStdString());
  } catch (const std::exception& e) {
    // read_force_log's InputError names the file, the line and the column.
    const QString what = QString::fromStdString(e.what());
    return what.contains(path) ? what : error_text(path, e.what(), "");
  }
  showForceLog(log);
  return {};
}

void ForcePlot::showForceLog(const robot::ForceLog& log) {
  Impl& d = *impl_;
  d.feed->clear();
  d.reset_data();
  d.live = false;
  d.paused = false;
  d.marker_span_s = log.samples.size() >= 2
                        ? std::max(1e-3, std::abs((log.samples.back().host_time_s != 0.0
                                                       ? log.samples.back().host_time_s -
                                                             log.samples.front().host_time_s
                                                       : log.samples.back().source_time_s -
                                                             log.samples.front().source_time_s)))
                        : 1.0;
  for (const robot::ForceLogSample& s : log.samples) d.add_sample(s);
  d.rebuild_graphs();

  const QLocale locale;
  const QString file = QString::fromStdString(log.path.filename().string());
  const QString kind = log.format == robot::ForceLogFormat::kFt300Recording
                           ? tr("FT 300 recording")
                           : tr("DrawerBench force log");
  d.log_title = file;
  d.log_status = tr("%1 · %2 · %3 samples · %4 s")
                     .arg(file, kind, locale.toString(static_cast<qulonglong>(log.samples.size())))
                     .arg(d.points.empty() ? 0.0 : d.points.back().x, 0, 'f', 1);
  if (log.nominal_rate_hz > 0.0) {
    d.log_status += tr(" · %1 Hz").arg(log.nominal_rate_hz, 0, 'g', 4);
    if (log.rate_assumed) d.log_status += tr(" assumed (no time column)");
  }
  QStringList tips;
  tips << QString::fromStdString(log.path.string());
  if (!log.source.empty()) tips << tr("source: %1").arg(QString::fromStdString(log.source));
  if (!log.start_time.empty())
    tips << tr("started: %1").arg(QString::fromStdString(log.start_time));
  for (const std::string& w : log.warnings) tips << QString::fromStdString(w);
  d.status->setToolTip(tips.join('\n'));

  d.apply_interactions();
  resetView();
  d.update_note();
  d.update_texts();
  d.dirty = true;
}

bool ForcePlot::isShowingLog() const { return !impl_->live; }

QString ForcePlot::exportImage(const QString& path, int width, int height) {
  Impl& d = *impl_;
  const QFileInfo info(path);
  const QString ext = info.suffix().toLower();
  if (ext != "png" && ext != "pdf" && ext != "svg")
    return error_text(path, "unknown image format '" + ext.toStdString() + "'",
                      "name the file .png, .pdf or .svg");
  if (!info.absoluteDir().exists())
    return error_text(path,
                      "the directory '" + info.absolutePath().toStdString() + "' does not exist",
                      "create it first");
  // Pending samples and texts are drawn first, so the image shows what the screen will.
  d.frame_tick(QCustomPlot::rpQueuedReplot);
  if (width <= 0) width = d.plot->width() > 1 ? d.plot->width() : kDefaultExportWidth;
  if (height <= 0) height = d.plot->height() > 1 ? d.plot->height() : kDefaultExportHeight;

  const QCP::AntialiasedElements not_antialiased = d.plot->notAntialiasedElements();
  d.plot->setNotAntialiasedElements(QCP::aeNone);
  bool ok = false;
  if (ext == "png") {
    ok = d.plot->savePng(path, width, height);
  } else if (ext == "pdf") {
    ok = d.plot->savePdf(path, width, height, QCP::epNoCosmetic, QStringLiteral("DrawerBench"),
                         d.title->text());
  } else {
    QSvgGenerator generator;
    generator.setFileName(path);
    generator.setSize(QSize(width, height));
    generator.setViewBox(QRect(0, 0, width, height));
    generator.setTitle(d.title->text());
    generator.setDescription(QStringLiteral("DrawerBench force plot"));
    QCPPainter painter;
    if (painter.begin(&generator)) {
      d.plot->toPainter(&painter, width, height);
      ok = painter.end();
    }
    ok = ok && QFileInfo(path).size() > 0;
  }
  d.plot->setNotAntialiasedElements(not_antialiased);
  d.plot->replot(QCustomPlot::rpQueuedReplot);  // the layout back at the widget's size
  if (!ok)
    return error_text(path, "the " + ext.toUpper().toStdString() + " image cannot be written",
                      "check that the directory is writable and the disk is not full");
  return {};
}

void ForcePlot::updateNow() { impl_->frame_tick(QCustomPlot::rpImmediateRefresh); }

std::size_t ForcePlot::heldSamples() const { return impl_->points.size(); }
std::uint64_t ForcePlot::receivedSamples() const { return impl_->received; }
std::uint64_t ForcePlot::droppedFromFeed() const { return impl_->feed->dropped(); }
double ForcePlot::latestTime() const { return impl_->latest_x(); }
int ForcePlot::phaseMarkerCount() const { return static_cast<int>(impl_->markers.size()); }
QString ForcePlot::statusText() const { return impl_->status->text(); }
QCustomPlot* ForcePlot::customPlot() const { return impl_->plot; }
QCPAxisRect* ForcePlot::forceRect() const { return impl_->force_rect; }
QCPAxisRect* ForcePlot::momentRect() const { return impl_->moment_rect; }
QCPGraph* ForcePlot::graph(Channel channel) const {
  return impl_->graphs[static_cast<std::size_t>(channel)];
}

void ForcePlot::changeEvent(QEvent* event) {
  QWidget::changeEvent(event);
  if (event->type() == QEvent::PaletteChange || event->type() == QEvent::ApplicationPaletteChange) {
    impl_->apply_style();
    impl_->plot->replot(QCustomPlot::rpQueuedReplot);
  }
}

}  // namespace drawerbench::widgets
