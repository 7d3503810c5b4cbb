#include "widgets/model_view.hpp"

#include <vtkActor.h>
#include <vtkArrowSource.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkIdTypeArray.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Geometry>
#include <QFontMetrics>
#include <QLinearGradient>
#include <QMouseEvent>
#include <QPainter>
#include <QTimer>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <optional>

namespace drawerbench::widgets {

namespace {

template <class T>
using Ptr = vtkSmartPointer<T>;

// Geometry made of line segments, optionally one colour per segment (8-bit cell scalars).
struct Lines {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 2>> segments;
  std::vector<Rgb> colours;  // empty, or one per segment

  int add_point(const Eigen::Vector3d& p) {
    points.push_back(p);
    return static_cast<int>(points.size()) - 1;
  }
  void add(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    segments.push_back({add_point(a), add_point(b)});
  }
  void add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Rgb& colour) {
    add(a, b);
    colours.push_back(colour);
  }
};

// One vertex cell per point 0..n-1.
void set_vertex_cells(vtkCellArray* cells, vtkIdType n) {
  auto offsets = Ptr<vtkIdTypeArray>::New();
  auto connectivity = Ptr<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(n + 1);
  connectivity->SetNumberOfValues(n);
  for (vtkIdType i = 0; i <= n; ++i) offsets->SetValue(i, i);
  for (vtkIdType i = 0; i < n; ++i) connectivity->SetValue(i, i);
  cells->SetData(offsets, connectivity);
}

// The cloud's polydata: float points, 8-bit RGB point scalars, vertex cells.
struct CloudPolyData {
  Ptr<vtkPoints> points = Ptr<vtkPoints>::New();
  Ptr<vtkUnsignedCharArray> colours = Ptr<vtkUnsignedCharArray>::New();
  Ptr<vtkCellArray> verts = Ptr<vtkCellArray>::New();
  Ptr<vtkPolyData> data = Ptr<vtkPolyData>::New();
  vtkIdType vert_count = -1;

  CloudPolyData() {
    points->SetDataTypeToFloat();
    colours->SetNumberOfComponents(3);
    colours->SetName("rgb");
    data->SetPoints(points);
    data->GetPointData()->SetScalars(colours);
    data->SetVerts(verts);
  }
  // Resizes to n points; the caller fills pointers xyz() and rgb(), then calls done().
  void resize(vtkIdType n) {
    points->SetNumberOfPoints(n);
    colours->SetNumberOfTuples(n);
    if (vert_count != n) {
      set_vertex_cells(verts, n);
      vert_count = n;
    }
  }
  float* xyz() { return static_cast<float*>(points->GetVoidPointer(0)); }
  std::uint8_t* rgb() { return colours->GetPointer(0); }
  void done() {
    points->Modified();
    colours->Modified();
    verts->Modified();
    data->Modified();
  }
};

Ptr<vtkActor> make_cloud_actor(vtkPolyData* poly, float point_size) {
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->SetScalarModeToUsePointData();
  mapper->SetColorModeToDirectScalars();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(point_size);
  actor->GetProperty()->LightingOff();
  actor->PickableOff();
  return actor;
}

Ptr<vtkPolyData> to_polydata(const Lines& lines) {
  auto points = Ptr<vtkPoints>::New();
  points->SetNumberOfPoints(static_cast<vtkIdType>(lines.points.size()));
  for (std::size_t i = 0; i < lines.points.size(); ++i) {
    points->SetPoint(static_cast<vtkIdType>(i), lines.points[i].data());
  }
  auto cells = Ptr<vtkCellArray>::New();
  for (const auto& s : lines.segments) {
    const vtkIdType ids[2] = {s[0], s[1]};
    cells->InsertNextCell(2, ids);
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(cells);
  if (!lines.colours.empty()) {
    auto colours = Ptr<vtkUnsignedCharArray>::New();
    colours->SetNumberOfComponents(3);
    for (const Rgb& c : lines.colours) colours->InsertNextTypedTuple(c.data());
    poly->GetCellData()->SetScalars(colours);
  }
  return poly;
}

// A box in its own frame (box_corners with the identity), as 6 quads (for surfaces, wireframes
// and picking).
Ptr<vtkPolyData> box_polydata(double width_m, double height_m, double depth_m) {
  const auto corners = box_corners(Eigen::Matrix4d::Identity(), width_m, height_m, depth_m);
  auto points = Ptr<vtkPoints>::New();
  for (const auto& c : corners) points->InsertNextPoint(c.data());
  auto polys = Ptr<vtkCellArray>::New();
  for (const auto& f : box_faces()) {
    const vtkIdType ids[4] = {f[0], f[1], f[2], f[3]};
    polys->InsertNextCell(4, ids);
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  return poly;
}

Ptr<vtkPolyData> box_edges_polydata(double width_m, double height_m, double depth_m) {
  const auto corners = box_corners(Eigen::Matrix4d::Identity(), width_m, height_m, depth_m);
  Lines lines;
  for (const auto& e : box_edges()) {
    lines.add(corners[static_cast<std::size_t>(e[0])], corners[static_cast<std::size_t>(e[1])]);
  }
  return to_polydata(lines);
}

Ptr<vtkPolyData> arrow_polydata() {
  auto source = Ptr<vtkArrowSource>::New();
  source->SetTipResolution(20);
  source->SetShaftResolution(12);
  source->SetTipLength(0.25);
  source->SetTipRadius(0.085);
  source->SetShaftRadius(0.032);
  source->Update();
  auto poly = Ptr<vtkPolyData>::New();
  poly->DeepCopy(source->GetOutput());
  return poly;
}

void set_colour(vtkActor* actor, const Rgb& c) {
  actor->GetProperty()->SetColor(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
}

// Flat colour, no lighting: colours on screen are the colours asked for.
Ptr<vtkActor> make_actor(vtkPolyData* poly, const Rgb& colour, double line_width = 1.0) {
  auto mapper = Ptr<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  set_colour(actor, colour);
  actor->GetProperty()->LightingOff();
  actor->GetProperty()->SetLineWidth(static_cast<float>(line_width));
  actor->PickableOff();
  return actor;
}

// Shaded (for arrows: a little light shows their shape).
Ptr<vtkActor> make_shaded_actor(vtkPolyData* poly, const Rgb& colour) {
  auto actor = make_actor(poly, colour);
  vtkProperty* p = actor->GetProperty();
  p->LightingOn();
  p->SetAmbient(0.45);
  p->SetDiffuse(0.6);
  p->SetSpecular(0.2);
  return actor;
}

Ptr<vtkMatrix4x4> to_vtk(const Eigen::Matrix4d& m) {
  auto out = Ptr<vtkMatrix4x4>::New();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out->SetElement(r, c, m(r, c));
  }
  return out;
}

// Maps the arrow source's unit +x arrow to one from `from` along `direction` of `length`, its
// radius scaled by `thickness` (metres per unit: the source's shaft is 0.032 units thick).
Eigen::Matrix4d arrow_matrix(const Eigen::Vector3d& from, const Eigen::Vector3d& direction,
                             double length, double thickness) {
  const Eigen::Vector3d d = direction.normalized();
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = d * length;
  m.block<3, 1>(0, 1) = e1 * thickness;
  m.block<3, 1>(0, 2) = e2 * thickness;
  m.block<3, 1>(0, 3) = from;
  return m;
}

Eigen::Matrix4d inverse_rigid(const Eigen::Matrix4d& T) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d Rt = T.block<3, 3>(0, 0).transpose();
  out.block<3, 3>(0, 0) = Rt;
  out.block<3, 1>(0, 3) = -Rt * T.block<3, 1>(0, 3);
  return out;
}

constexpr double kBackgroundBottom[3] = {0.045, 0.05, 0.065};
constexpr double kBackgroundTop[3] = {0.20, 0.225, 0.27};
constexpr Rgb kSelectedColour{255, 255, 255};
constexpr double kHypothesisLineWidth = 2.0;
constexpr double kSelectedLineWidth = 4.0;
constexpr int kClickSlopPx = 4;

}  // namespace

struct ModelView::Impl {
  // --- GUI thread: what is shown, as plain data (the VTK objects below belong to the render
  // thread once the view exists and are only changed through VtkView::post).
  std::filesystem::path demo_dir;
  std::optional<recording::DemonstrationMeta> meta;
  std::optional<recording::CameraIntrinsics> intrinsics;
  int frame = -1;
  std::shared_ptr<const Cloud> cloud = std::make_shared<Cloud>();
  std::shared_ptr<const Cloud> coarse_cloud;  // the subset of `cloud`, made when first needed
  std::array<double, 6> cloud_bounds{0, 0, 0, 0, 0, 0};
  QString error;
  std::optional<vision::DetectionResult> detection;
  std::vector<Eigen::Matrix4d> hypothesis_poses;
  std::vector<std::array<double, 3>> hypothesis_sizes;  // width, height, depth (for picking)
  std::vector<Rgb> hypothesis_colours;
  int selected = -1;
  ViewPreset preset = ViewPreset::kCamera;
  std::optional<QPoint> press_position;
  bool hud = true;
  bool coarse_shown = false;  // the subset is drawn instead of the whole cloud
  bool chosen_shown = false;
  bool hinge_shown = false;
  ModelView::Decimation decimation = ModelView::Decimation::kAuto;
  double full_frame_ms = 0.0;
  QTimer wheel_timer;
  std::size_t robot_points = 0, marker_points = 0;
  std::size_t hypothesis_pool = 0;  // actors made so far (the pool only grows)

  // --- render thread
  // The cloud: one polydata, a vertex cell per point, 8-bit colours; and the subset drawn while
  // the mouse moves the view on a slow renderer.
  CloudPolyData full, coarse;
  Ptr<vtkActor> cloud_actor = make_cloud_actor(full.data, 2.0f);
  Ptr<vtkActor> coarse_actor = make_cloud_actor(coarse.data, 3.0f);

  // Hypotheses: a pool of actors that only grows (hidden when unused).
  std::vector<Ptr<vtkActor>> hypothesis_actors;

  // The chosen model, drawn in S_A and moved by its user matrix.
  Ptr<vtkActor> chosen_faces, chosen_edges;
  std::array<Ptr<vtkActor>, 3> axes;
  Ptr<vtkActor> opening_arrow, hinge;
  Ptr<vtkPolyData> arrow = arrow_polydata();
  Eigen::Matrix4d opening_arrow_local = Eigen::Matrix4d::Identity();  // GUI thread
  std::array<Eigen::Matrix4d, 3> axes_local{};                        // GUI thread

  Ptr<vtkActor> frustum, triads, path_lines, path_points;
  Ptr<vtkActor> robot_links, robot_joints, markers;  // the arm; failed poses (red)
  Ptr<vtkActor> tool;                                // the tool's bodies (cell colours)
  std::size_t tool_bodies = 0;                       // GUI thread

  // A random subset of at most kInteractivePoints (a hash of the index, so no stripes from
  // the image's rows).
  static std::shared_ptr<const Cloud> subset_of(const Cloud& cloud) {
    const std::size_t n = cloud.size();
    const double keep =
        std::min(1.0, static_cast<double>(kInteractivePoints) / std::max<std::size_t>(n, 1));
    const auto threshold = static_cast<std::uint32_t>(keep * 4294967295.0);
    auto out = std::make_shared<Cloud>();
    out->xyz.reserve(3 * (static_cast<std::size_t>(keep * static_cast<double>(n)) + 16));
    out->rgb.reserve(out->xyz.capacity());
    for (std::size_t i = 0; i < n; ++i) {
      const auto h = static_cast<std::uint32_t>(static_cast<std::uint32_t>(i) * 2654435761u);
      if (h > threshold) continue;
      out->xyz.insert(out->xyz.end(), &cloud.xyz[3 * i], &cloud.xyz[3 * i] + 3);
      out->rgb.insert(out->rgb.end(), &cloud.rgb[3 * i], &cloud.rgb[3 * i] + 3);
    }
    return out;
  }

  // Copies a cloud into one of the polydata (render thread).
  static void upload(CloudPolyData& target, const Cloud& source) {
    const auto n = static_cast<vtkIdType>(source.size());
    target.resize(n);
    if (n > 0) {
      std::memcpy(target.xyz(), source.xyz.data(), source.xyz.size() * sizeof(float));
      std::memcpy(target.rgb(), source.rgb.data(), source.rgb.size());
    }
    target.done();
  }

  bool should_decimate() const {
    if (cloud->size() <= kInteractivePoints) return false;
    switch (decimation) {
      case ModelView::Decimation::kAlways:
        return true;
      case ModelView::Decimation::kNever:
        return false;
      case ModelView::Decimation::kAuto:
        return full_frame_ms > kSlowFrameMs;
    }
    return false;
  }
};

namespace {

std::array<double, 6> bounds_of(const Cloud& cloud) {
  if (cloud.size() == 0) return {0, 0, 0, 0, 0, 0};
  std::array<double, 6> b{1e300, -1e300, 1e300, -1e300, 1e300, -1e300};
  for (std::size_t i = 0; i < cloud.xyz.size(); i += 3) {
    for (std::size_t k = 0; k < 3; ++k) {
      const double v = cloud.xyz[i + k];
      b[2 * k] = std::min(b[2 * k], v);
      b[2 * k + 1] = std::max(b[2 * k + 1], v);
    }
  }
  return b;
}

// Where a ray (origin o, direction u, box frame coordinates) enters a centred box of half sizes
// h, as its parameter; nullopt when it misses or the box lies behind.
std::optional<double> ray_box(const Eigen::Vector3d& o, const Eigen::Vector3d& u,
                              const Eigen::Vector3d& h) {
  double t0 = -1e300, t1 = 1e300;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(u[k]) < 1e-12) {
      if (std::abs(o[k]) > h[k]) return std::nullopt;
      continue;
    }
    double a = (-h[k] - o[k]) / u[k], b = (h[k] - o[k]) / u[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1 || t1 < 0) return std::nullopt;
  return t0 >= 0 ? t0 : t1;
}

// A new input for an actor's mapper, set on the render thread.
void set_input(VtkView& view, vtkActor* actor, Ptr<vtkPolyData> poly) {
  view.post([actor, poly](vtkRenderer*) {
    vtkPolyDataMapper::SafeDownCast(actor->GetMapper())->SetInputData(poly);
  });
}

}  // namespace

ModelView::ModelView(QWidget* parent) : VtkView(parent), d_(std::make_unique<Impl>()) {
  auto& d = *d_;
  d.coarse_actor->VisibilityOff();
  d.wheel_timer.setSingleShot(true);
  d.wheel_timer.setInterval(250);
  connect(&d.wheel_timer, &QTimer::timeout, this, &ModelView::endInteraction);
  // llvmpipe draws while the render thread waits; a GPU queues its work and returns, so only a
  // software renderer ever measures slow frames with the whole cloud.
  connect(this, &VtkView::frameShown, this, [this](double ms) {
    if (!d_->coarse_shown && d_->cloud->size() > 0) d_->full_frame_ms = ms;
  });

  // The chosen model's actors exist from the start (hidden), filled by setDetection.
  d.chosen_faces = make_actor(box_polydata(1, 1, 1), kChosenBoxColour);
  d.chosen_faces->GetProperty()->SetOpacity(0.22);
  d.chosen_edges = make_actor(box_edges_polydata(1, 1, 1), kChosenBoxColour, 3.0);
  for (std::size_t i = 0; i < 3; ++i) d.axes[i] = make_shaded_actor(d.arrow, kAxisColours[i]);
  d.opening_arrow = make_shaded_actor(d.arrow, kOpeningColour);
  d.hinge = make_actor(to_polydata(Lines{}), kHingeColour, 4.0);
  for (vtkActor* a : {d.chosen_edges.Get(), d.axes[0].Get(), d.axes[1].Get(), d.axes[2].Get(),
                      d.opening_arrow.Get(), d.hinge.Get(), d.chosen_faces.Get()}) {
    a->VisibilityOff();
  }

  d.frustum = make_actor(to_polydata(Lines{}), kFrustumColour, 1.5);
  d.frustum->GetProperty()->SetOpacity(0.85);
  d.frustum->VisibilityOff();
  d.triads = make_actor(to_polydata(Lines{}), {255, 255, 255}, 3.0);
  d.path_lines = make_actor(to_polydata(Lines{}), kPathColour, 3.0);
  d.path_points = make_actor(to_polydata(Lines{}), kPathColour);
  d.path_points->GetProperty()->SetPointSize(7.0f);
  d.path_points->GetProperty()->SetRepresentationToPoints();
  d.robot_links = make_actor(to_polydata(Lines{}), {170, 178, 190}, 7.0);
  d.robot_joints = make_actor(to_polydata(Lines{}), {90, 150, 230});
  d.robot_joints->GetProperty()->SetPointSize(11.0f);
  d.robot_joints->GetProperty()->SetRepresentationToPoints();
  d.tool = make_shaded_actor(to_polydata(Lines{}), {160, 160, 160});
  d.markers = make_actor(to_polydata(Lines{}), {235, 40, 40});
  d.markers->GetProperty()->SetPointSize(14.0f);
  d.markers->GetProperty()->SetRepresentationToPoints();

  post([&d](vtkRenderer* ren) {
    ren->GradientBackgroundOn();
    ren->SetBackground(kBackgroundBottom[0], kBackgroundBottom[1], kBackgroundBottom[2]);
    ren->SetBackground2(kBackgroundTop[0], kBackgroundTop[1], kBackgroundTop[2]);
    ren->AddActor(d.cloud_actor);
    ren->AddActor(d.coarse_actor);
    for (vtkActor* a : {d.chosen_edges.Get(), d.axes[0].Get(), d.axes[1].Get(), d.axes[2].Get(),
                        d.opening_arrow.Get(), d.hinge.Get(), d.chosen_faces.Get(), d.frustum.Get(),
                        d.triads.Get(), d.path_lines.Get(), d.path_points.Get(),
                        d.robot_links.Get(), d.robot_joints.Get(), d.tool.Get(), d.markers.Get()}) {
      ren->AddActor(a);
    }
  });
  resetCamera();
}

// The render thread's closures refer to d_: stop it before d_ goes.
ModelView::~ModelView() { stop_rendering(); }

// --- the cloud

QString ModelView::setDemonstration(const QString& dir) {
  try {
    setDemonstration(prepare_demonstration(dir.toStdString()));
  } catch (const std::exception& e) {
    d_->error = QString::fromStdString(e.what());
    return d_->error;
  }
  return {};
}

void ModelView::setDemonstration(PreparedDemonstration prepared) {
  auto& d = *d_;
  d.demo_dir = prepared.dir;
  d.intrinsics = prepared.meta.intrinsics;
  d.meta = std::move(prepared.meta);
  d.frame = 0;
  d.error.clear();
  setCloudData(std::make_shared<const Cloud>(std::move(prepared.cloud)));
  updateFrustum();
  updateChosen();
  resetCamera();
  Q_EMIT frameChanged(0);
}

int ModelView::frameCount() const {
  return d_->meta ? static_cast<int>(d_->meta->frames.size()) : 0;
}

int ModelView::currentFrame() const { return d_->frame; }

std::size_t ModelView::pointCount() const { return d_->cloud->size(); }

QString ModelView::lastError() const { return d_->error; }

void ModelView::setInteractiveDecimation(Decimation mode) { d_->decimation = mode; }

ModelView::Decimation ModelView::interactiveDecimation() const { return d_->decimation; }

std::size_t ModelView::renderedPointCount() const {
  const auto& d = *d_;
  if (d.coarse_shown && d.coarse_cloud) return d.coarse_cloud->size();
  return d.cloud->size();
}

double ModelView::lastFullFrameMs() const { return d_->full_frame_ms; }

void ModelView::setCloudData(std::shared_ptr<const Cloud> cloud) {
  auto& d = *d_;
  d.cloud = std::move(cloud);
  d.cloud_bounds = bounds_of(*d.cloud);
  d.coarse_cloud = d.coarse_shown ? Impl::subset_of(*d.cloud) : nullptr;
  post([&d, full = d.cloud, coarse = d.coarse_cloud](vtkRenderer*) {
    Impl::upload(d.full, *full);
    if (coarse) Impl::upload(d.coarse, *coarse);
  });
}

void ModelView::beginInteraction() {
  auto& d = *d_;
  if (!d.should_decimate() || d.coarse_shown) return;
  d.coarse_shown = true;
  if (!d.coarse_cloud) {
    d.coarse_cloud = Impl::subset_of(*d.cloud);
    post([&d, coarse = d.coarse_cloud](vtkRenderer*) { Impl::upload(d.coarse, *coarse); });
  }
  post([&d](vtkRenderer*) {
    d.cloud_actor->VisibilityOff();
    d.coarse_actor->VisibilityOn();
  });
}

void ModelView::endInteraction() {
  auto& d = *d_;
  d.wheel_timer.stop();
  if (!d.coarse_shown) return;
  d.coarse_shown = false;
  post([&d](vtkRenderer*) {
    d.coarse_actor->VisibilityOff();
    d.cloud_actor->VisibilityOn();
  });
}

void ModelView::setCloud(const recording::Frame& frame,
                         const recording::CameraIntrinsics& intrinsics, double depth_scale_m) {
  auto& d = *d_;
  auto cloud = std::make_shared<Cloud>();
  frame_to_cloud(frame, intrinsics, depth_scale_m, *cloud);
  d.intrinsics = intrinsics;
  d.frame = -1;
  setCloudData(std::move(cloud));
  updateFrustum();
  request_render();
}

void ModelView::setFrame(int index) {
  auto& d = *d_;
  if (!d.meta) return;
  if (index < 0 || index >= frameCount()) {
    d.error = QString("frame %1 is out of range (0..%2)").arg(index).arg(frameCount() - 1);
    Q_EMIT errorOccurred(d.error);
    return;
  }
  if (index == d.frame) return;
  try {
    const recording::Frame frame = recording::read_frame(d.demo_dir, *d.meta, index);
    setCloud(frame, d.meta->intrinsics, d.meta->depth_scale_m);
  } catch (const std::exception& e) {
    d.error = QString::fromStdString(e.what());
    Q_EMIT errorOccurred(d.error);
    return;
  }
  d.frame = index;
  d.error.clear();
  updateChosen();
  request_render();
  Q_EMIT frameChanged(index);
}

// --- the detection

void ModelView::setDetection(const vision::DetectionResult& result) {
  d_->detection = result;
  d_->selected = -1;
  rebuildDetection();
}

void ModelView::clearDetection() {
  d_->detection.reset();
  d_->selected = -1;
  rebuildDetection();
}

int ModelView::hypothesisCount() const { return static_cast<int>(d_->hypothesis_poses.size()); }

int ModelView::selectedHypothesis() const { return d_->selected; }

void ModelView::setSelectedHypothesis(int index) {
  auto& d = *d_;
  if (index < -1 || index >= hypothesisCount()) index = -1;
  d.selected = index;
  post([&d, index, colours = d.hypothesis_colours](vtkRenderer*) {
    for (std::size_t i = 0; i < colours.size(); ++i) {
      vtkActor* a = d.hypothesis_actors[i];
      const bool selected = static_cast<int>(i) == index;
      set_colour(a, selected ? kSelectedColour : colours[i]);
      a->GetProperty()->SetLineWidth(
          static_cast<float>(selected ? kSelectedLineWidth : kHypothesisLineWidth));
    }
  });
}

Eigen::Matrix4d ModelView::hypothesisPose(int index) const {
  if (index < 0 || index >= hypothesisCount()) return Eigen::Matrix4d::Identity();
  return d_->hypothesis_poses[static_cast<std::size_t>(index)];
}

Eigen::Matrix4d ModelView::chosenPose() const {
  if (!d_->detection) return Eigen::Matrix4d::Identity();
  return model_pose_at_frame(*d_->detection, std::max(d_->frame, 0));
}

int ModelView::hypothesisAt(const QPoint& position) {
  auto& d = *d_;
  // The ray through the pixel, from the near plane to the far plane of the current camera,
  // against each box (the boxes VTK draws: box_corners of the pose and size).
  const double ratio = devicePixelRatioF();
  const double height_px = height() * ratio;
  const double x = position.x() * ratio, y = height_px - position.y() * ratio - 1;
  double near_w[3], far_w[3];
  const double near_d[3] = {x, y, 0.0}, far_d[3] = {x, y, 1.0};
  display_to_world(near_d, near_w);
  display_to_world(far_d, far_w);
  const Eigen::Vector3d origin(near_w[0], near_w[1], near_w[2]);
  const Eigen::Vector3d dir = Eigen::Vector3d(far_w[0], far_w[1], far_w[2]) - origin;
  if (!(dir.norm() > 1e-12)) return -1;
  int best = -1;
  double best_t = 1e300;
  for (int i = 0; i < hypothesisCount(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Matrix4d inv = inverse_rigid(d.hypothesis_poses[k]);
    const Eigen::Vector3d o = (inv * origin.homogeneous()).head<3>();
    const Eigen::Vector3d u = inv.block<3, 3>(0, 0) * dir;
    const auto& size = d.hypothesis_sizes[k];
    const auto t = ray_box(o, u, Eigen::Vector3d(0.5 * size[2], 0.5 * size[0], 0.5 * size[1]));
    if (t && *t < best_t) {
      best_t = *t;
      best = i;
    }
  }
  return best;
}

void ModelView::rebuildDetection() {
  auto& d = *d_;
  d.hypothesis_poses.clear();
  d.hypothesis_sizes.clear();
  d.hypothesis_colours.clear();
  const std::vector<vision::Hypothesis> none;
  const auto& hypotheses = d.detection ? d.detection->hypotheses : none;
  const std::vector<double> relative = relative_scores(hypotheses);
  const Eigen::Vector3d up = d.detection ? detection_up(*d.detection) : -Eigen::Vector3d::UnitY();
  struct Box {
    Ptr<vtkPolyData> poly;
    Ptr<vtkMatrix4x4> pose;
  };
  std::vector<Box> boxes;
  for (const vision::Hypothesis& h : hypotheses) {
    const double w = std::max(h.width_m, 0.01), ht = std::max(h.height_m, 0.01);
    d.hypothesis_poses.push_back(hypothesis_frame(h, up));
    d.hypothesis_sizes.push_back({w, ht, kHypothesisDepthM});
    d.hypothesis_colours.push_back(confidence_colour(relative[d.hypothesis_colours.size()]));
    boxes.push_back({box_polydata(w, ht, kHypothesisDepthM), to_vtk(d.hypothesis_poses.back())});
  }
  // New actors for the pool are made here and added on the render thread.
  std::vector<Ptr<vtkActor>> added;
  for (std::size_t i = d.hypothesis_pool; i < boxes.size(); ++i) {
    auto actor = make_actor(box_polydata(1, 1, 1), confidence_colour(0));
    actor->GetProperty()->SetRepresentationToWireframe();
    added.push_back(actor);
  }
  d.hypothesis_pool = std::max(d.hypothesis_pool, boxes.size());

  // The chosen model in S_A: the box, its axes, the opening direction; the hinge in C.
  const bool chosen = d.detection && d.detection->cls != vision::ArticulationClass::kUnknown &&
                      d.detection->width_m > 0 && d.detection->height_m > 0;
  d.chosen_shown = chosen;
  Ptr<vtkPolyData> faces, edges, hinge_poly;
  if (chosen) {
    const vision::DetectionResult& m = *d.detection;
    faces = box_polydata(m.width_m, m.height_m, kChosenDepthM);
    edges = box_edges_polydata(m.width_m, m.height_m, kChosenDepthM);
    // S_A's axes from the box's near face (the origin itself lies on the front's surface,
    // where the cloud's points would hide them).
    const double axis_length = std::clamp(0.45 * std::min(m.width_m, m.height_m), 0.08, 0.2);
    const Eigen::Vector3d axes_origin(-0.5 * kChosenDepthM, 0, 0);
    for (int i = 0; i < 3; ++i) {
      d.axes_local[static_cast<std::size_t>(i)] =
          arrow_matrix(axes_origin, Eigen::Vector3d::Unit(i), axis_length, axis_length);
    }
    // The opening direction from the handle (or the centre), in S_A so that it moves along.
    const Eigen::Matrix4d A_C = inverse_rigid(m.T_C_A);
    Eigen::Vector3d from_A = Eigen::Vector3d::Zero();
    if (m.handle_C) from_A = (A_C * m.handle_C->homogeneous()).head<3>();
    Eigen::Vector3d dir_A = A_C.block<3, 3>(0, 0) * m.opening_direction_C;
    if (!(dir_A.norm() > 1e-9)) dir_A = -Eigen::Vector3d::UnitX();
    const double opening_length = std::clamp(0.4 * std::max(m.width_m, m.height_m), 0.12, 0.25);
    d.opening_arrow_local = arrow_matrix(from_A, dir_A, opening_length, 0.12);
    Lines hinge;
    if (const auto segment = hinge_segment(m)) hinge.add(segment->first, segment->second);
    hinge_poly = to_polydata(hinge);
    d.hinge_shown = !hinge.segments.empty();
  } else {
    d.hinge_shown = false;
  }
  post([&d, boxes = std::move(boxes), added = std::move(added), chosen, faces, edges, hinge_poly,
        hinge_shown = d.hinge_shown](vtkRenderer* ren) {
    for (const auto& actor : added) {
      ren->AddActor(actor);
      d.hypothesis_actors.push_back(actor);
    }
    for (std::size_t i = 0; i < d.hypothesis_actors.size(); ++i) {
      vtkActor* actor = d.hypothesis_actors[i];
      if (i >= boxes.size()) {
        actor->VisibilityOff();
        continue;
      }
      vtkPolyDataMapper::SafeDownCast(actor->GetMapper())->SetInputData(boxes[i].poly);
      actor->SetUserMatrix(boxes[i].pose);
      actor->VisibilityOn();
    }
    for (vtkActor* a : {d.chosen_faces.Get(), d.chosen_edges.Get(), d.axes[0].Get(),
                        d.axes[1].Get(), d.axes[2].Get(), d.opening_arrow.Get(), d.hinge.Get()}) {
      a->SetVisibility(chosen);
    }
    if (!chosen) return;
    vtkPolyDataMapper::SafeDownCast(d.chosen_faces->GetMapper())->SetInputData(faces);
    vtkPolyDataMapper::SafeDownCast(d.chosen_edges->GetMapper())->SetInputData(edges);
    vtkPolyDataMapper::SafeDownCast(d.hinge->GetMapper())->SetInputData(hinge_poly);
    d.hinge->SetVisibility(hinge_shown);
  });
  setSelectedHypothesis(d.selected);
  updateChosen();
  request_render();
}

void ModelView::updateChosen() {
  auto& d = *d_;
  if (!d.detection || !d.chosen_shown) return;
  const Eigen::Matrix4d pose = chosenPose();
  std::array<Ptr<vtkMatrix4x4>, 3> axes;
  for (std::size_t i = 0; i < 3; ++i) axes[i] = to_vtk(pose * d.axes_local[i]);
  post(
      [&d, box = to_vtk(pose), axes, opening = to_vtk(pose * d.opening_arrow_local)](vtkRenderer*) {
        d.chosen_faces->SetUserMatrix(box);
        d.chosen_edges->SetUserMatrix(box);
        for (std::size_t i = 0; i < 3; ++i) d.axes[i]->SetUserMatrix(axes[i]);
        d.opening_arrow->SetUserMatrix(opening);
      });
}

// --- the frustum and the overlays

void ModelView::updateFrustum() {
  auto& d = *d_;
  if (!d.intrinsics || !(d.intrinsics->fx > 0) || !(d.intrinsics->fy > 0)) {
    post([&d](vtkRenderer*) { d.frustum->VisibilityOff(); });
    return;
  }
  const auto f = frustum_points(*d.intrinsics, kFrustumDepthM);
  Lines lines;
  for (int i = 1; i <= 4; ++i) {
    lines.add(f[0], f[static_cast<std::size_t>(i)]);
    lines.add(f[static_cast<std::size_t>(i)], f[static_cast<std::size_t>(i % 4 + 1)]);
  }
  // A triangle on the top edge (image up, -y), as camera displays draw it.
  const Eigen::Vector3d& tl = f[1];
  const Eigen::Vector3d& tr = f[2];
  const Eigen::Vector3d a = tl + 0.35 * (tr - tl), b = tl + 0.65 * (tr - tl);
  const Eigen::Vector3d apex = 0.5 * (tl + tr) - Eigen::Vector3d::UnitY() * 0.18 * (tr - tl).norm();
  lines.add(a, apex);
  lines.add(apex, b);
  post([&d, poly = to_polydata(lines)](vtkRenderer*) {
    vtkPolyDataMapper::SafeDownCast(d.frustum->GetMapper())->SetInputData(poly);
    d.frustum->VisibilityOn();
  });
}

void ModelView::setPoses(const std::vector<Eigen::Matrix4d>& poses_C, double size_m) {
  Lines lines;
  for (const Eigen::Matrix4d& T : poses_C) {
    const Eigen::Vector3d o = T.block<3, 1>(0, 3);
    for (int i = 0; i < 3; ++i) {
      lines.add(o, o + T.block<3, 1>(0, i).normalized() * size_m,
                kAxisColours[static_cast<std::size_t>(i)]);
    }
  }
  set_input(*this, d_->triads, to_polydata(lines));
}

namespace {
Ptr<vtkPolyData> vertex_polydata(const std::vector<Eigen::Vector3d>& points_C) {
  auto points = Ptr<vtkPoints>::New();
  auto verts = Ptr<vtkCellArray>::New();
  for (const auto& p : points_C) {
    const vtkIdType id = points->InsertNextPoint(p.data());
    verts->InsertNextCell(1, &id);
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetVerts(verts);
  return poly;
}
}  // namespace

void ModelView::setPath(const std::vector<Eigen::Vector3d>& points_C) {
  Lines lines;
  for (std::size_t i = 0; i + 1 < points_C.size(); ++i) lines.add(points_C[i], points_C[i + 1]);
  set_input(*this, d_->path_lines, to_polydata(lines));
  set_input(*this, d_->path_points, vertex_polydata(points_C));
}

void ModelView::setRobot(const std::vector<Eigen::Vector3d>& chain_C) {
  Lines lines;
  for (std::size_t i = 0; i + 1 < chain_C.size(); ++i) lines.add(chain_C[i], chain_C[i + 1]);
  set_input(*this, d_->robot_links, to_polydata(lines));
  set_input(*this, d_->robot_joints, vertex_polydata(chain_C));
  d_->robot_points = chain_C.size();
  // A moving robot redraws the scene often: on a slow renderer, the cloud's subset as while
  // dragging, the whole cloud again once the robot has stood still for a moment.
  beginInteraction();
  if (d_->coarse_shown) d_->wheel_timer.start();
}

std::size_t ModelView::robotPointCount() const { return d_->robot_points; }

namespace {

// Appends `part` (its points moved by T) to the output with one colour for all its cells.
void append_part(vtkPolyData* part, const Eigen::Matrix4d& T, const Rgb& colour, vtkPoints* points,
                 vtkCellArray* polys, vtkUnsignedCharArray* colours) {
  const vtkIdType base = points->GetNumberOfPoints();
  for (vtkIdType i = 0; i < part->GetNumberOfPoints(); ++i) {
    double p[3];
    part->GetPoint(i, p);
    const Eigen::Vector3d q = (T * Eigen::Vector4d(p[0], p[1], p[2], 1.0)).head<3>();
    points->InsertNextPoint(q.data());
  }
  vtkCellArray* cells = part->GetPolys();
  cells->InitTraversal();
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  std::vector<vtkIdType> moved;
  while (cells->GetNextCell(n, ids)) {
    moved.assign(ids, ids + n);
    for (auto& id : moved) id += base;
    polys->InsertNextCell(n, moved.data());
    colours->InsertNextTypedTuple(colour.data());
  }
}

}  // namespace

void ModelView::setTool(const std::vector<ToolSphere>& spheres, const std::vector<ToolBox>& boxes) {
  auto points = Ptr<vtkPoints>::New();
  auto polys = Ptr<vtkCellArray>::New();
  auto colours = Ptr<vtkUnsignedCharArray>::New();
  colours->SetNumberOfComponents(3);
  auto sphere = Ptr<vtkSphereSource>::New();
  sphere->SetThetaResolution(18);
  sphere->SetPhiResolution(12);
  sphere->SetRadius(1.0);
  sphere->Update();
  for (const ToolSphere& s : spheres) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.block<3, 3>(0, 0) *= s.radius_m;
    T.block<3, 1>(0, 3) = s.centre_C;
    append_part(sphere->GetOutput(), T, s.colour, points, polys, colours);
  }
  const Ptr<vtkPolyData> unit_box = box_polydata(1, 1, 1);  // 1 m along x, y and z
  for (const ToolBox& b : boxes) {
    Eigen::Matrix4d T = b.pose_C;
    for (int k = 0; k < 3; ++k) T.block<3, 1>(0, k) *= b.size_m[k];
    append_part(unit_box, T, b.colour, points, polys, colours);
  }
  auto poly = Ptr<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  poly->GetCellData()->SetScalars(colours);
  set_input(*this, d_->tool, poly);
  d_->tool_bodies = spheres.size() + boxes.size();
}

std::size_t ModelView::toolBodyCount() const { return d_->tool_bodies; }

void ModelView::setMarkers(const std::vector<Eigen::Vector3d>& points_C) {
  set_input(*this, d_->markers, vertex_polydata(points_C));
  d_->marker_points = points_C.size();
}

std::size_t ModelView::markerCount() const { return d_->marker_points; }

void ModelView::clearOverlays() {
  setPoses({});
  setPath({});
  setMarkers({});
}

// --- camera

void ModelView::setViewPreset(ViewPreset preset) {
  d_->preset = preset;
  applyPreset();
}

ViewPreset ModelView::viewPreset() const { return d_->preset; }

void ModelView::resetCamera() { setViewPreset(ViewPreset::kCamera); }

void ModelView::applyPreset() {
  auto& d = *d_;
  vtkCamera* camera = this->camera();
  const bool model = d.detection && d.detection->cls != vision::ArticulationClass::kUnknown &&
                     d.detection->width_m > 0 && d.detection->height_m > 0;
  // The scene's centre: the model, else the middle of the cloud, else 1 m ahead.
  Eigen::Vector3d centre(0, 0, 1);
  if (model) {
    centre = chosenPose().block<3, 1>(0, 3);
  } else if (d.cloud->size() > 0) {
    const auto& b = d.cloud_bounds;
    centre = Eigen::Vector3d(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
  }
  if (d.preset == ViewPreset::kCamera) {
    camera->SetPosition(0, 0, 0);
    camera->SetFocalPoint(0, 0, std::max(centre.z(), 0.3));
    camera->SetViewUp(0, -1, 0);
    if (d.intrinsics && d.intrinsics->fy > 0) {
      camera->SetViewAngle(camera_view_angle_deg(*d.intrinsics));
      const Eigen::Vector2d wc = camera_window_center(*d.intrinsics);
      camera->SetWindowCenter(wc.x(), wc.y());
    } else {
      camera->SetViewAngle(45.0);
      camera->SetWindowCenter(0, 0);
    }
    request_render();
    return;
  }
  const Eigen::Matrix4d frame = model ? chosenPose() : scene_frame_without_model(centre);
  const ViewDirection view = preset_direction(d.preset, frame);
  // What to fit: the model (front), the model and the camera (top, side); without a model, the
  // cloud's bounding box.
  std::vector<Eigen::Vector3d> points;
  double margin = 1.1;
  if (model) {
    const vision::DetectionResult& m = *d.detection;
    const bool front = d.preset == ViewPreset::kFront;
    double depth = kChosenDepthM;
    if (!front && !m.states_m.empty()) {
      depth += 2.0 * *std::max_element(m.states_m.begin(), m.states_m.end());
    }
    for (const auto& c : box_corners(frame, m.width_m, m.height_m, depth)) points.push_back(c);
    if (!front) points.push_back(Eigen::Vector3d::Zero());
    margin = front ? 1.6 : 1.4;
  } else if (d.cloud->size() > 0) {
    const auto& b = d.cloud_bounds;
    for (int i = 0; i < 8; ++i)
      points.emplace_back(b[i & 1], b[2 + ((i >> 1) & 1)], b[4 + (i >> 2)]);
    points.push_back(Eigen::Vector3d::Zero());
  } else {
    points = {centre - Eigen::Vector3d::Constant(0.5), centre + Eigen::Vector3d::Constant(0.5)};
  }
  constexpr double kViewAngleDeg = 30.0;
  const double aspect = height() > 0 ? static_cast<double>(width()) / height() : 4.0 / 3.0;
  const CameraPose pose = fit_view(view, points, kViewAngleDeg, aspect, margin);
  camera->SetWindowCenter(0, 0);
  camera->SetViewAngle(kViewAngleDeg);
  camera->SetPosition(pose.position.data());
  camera->SetFocalPoint(pose.focal_point.data());
  camera->SetViewUp(pose.view_up.data());
  request_render();
}

QPointF ModelView::projectToWidget(const Eigen::Vector3d& p_C) const {
  double display[3];
  world_to_display(p_C.data(), display);
  const double ratio = devicePixelRatioF();
  const double height_px = height() * ratio;
  return {display[0] / ratio, (height_px - display[1]) / ratio};
}

// --- the heads-up display: what is shown, drawn with QPainter over VTK's picture

namespace {

QString view_name(ViewPreset preset) {
  switch (preset) {
    case ViewPreset::kCamera:
      return "camera view";
    case ViewPreset::kFront:
      return "front view";
    case ViewPreset::kTop:
      return "top view";
    case ViewPreset::kSide:
      return "side view";
  }
  return {};
}

QString class_name(vision::ArticulationClass c) {
  return QString::fromStdString(vision::to_string(c));
}

QColor qcolor(const Rgb& c, int alpha = 255) { return QColor(c[0], c[1], c[2], alpha); }

}  // namespace

void ModelView::paintOverlay(QPainter& p) {
  if (!d_->hud) return;
  const auto& d = *d_;
  QStringList lines;
  if (d.meta && d.frame >= 0) {
    lines << QString("frame %1 / %2  ·  %L3 points")
                 .arg(d.frame)
                 .arg(frameCount() - 1)
                 .arg(d.cloud->size());
  } else if (d.cloud->size() > 0) {
    lines << QString("%L1 points").arg(d.cloud->size());
  }
  if (d.detection) {
    const vision::DetectionResult& m = *d.detection;
    if (m.cls == vision::ArticulationClass::kUnknown) {
      lines << QString("unknown: %1").arg(QString::fromStdString(m.reason));
    } else {
      QString state;
      const auto k = static_cast<std::size_t>(std::max(d.frame, 0));
      if (m.cls == vision::ArticulationClass::kDrawer && k < m.states_m.size()) {
        state = QString("  ·  open %1 cm").arg(100.0 * m.states_m[k], 0, 'f', 1);
      } else if (m.cls == vision::ArticulationClass::kDoor && k < m.states_rad.size()) {
        state = QString("  ·  open %1°").arg(m.states_rad[k] * 180.0 / 3.14159265358979, 0, 'f', 1);
      }
      lines << QString("%1  ·  confidence %2  ·  %3 × %4 m%5")
                   .arg(class_name(m.cls))
                   .arg(m.confidence, 0, 'f', 2)
                   .arg(m.width_m, 0, 'f', 2)
                   .arg(m.height_m, 0, 'f', 2)
                   .arg(state);
    }
    QString hyp = QString("%1 hypotheses").arg(m.hypotheses.size());
    if (d.selected >= 0 && d.selected < static_cast<int>(m.hypotheses.size())) {
      const vision::Hypothesis& h = m.hypotheses[static_cast<std::size_t>(d.selected)];
      hyp += QString("  ·  #%1 %2, score %3: %4")
                 .arg(d.selected)
                 .arg(class_name(h.cls))
                 .arg(h.score, 0, 'f', 1)
                 .arg(QString::fromStdString(h.verdict));
    }
    lines << hyp;
  }
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  p.setRenderHint(QPainter::TextAntialiasing);
  QFont font = p.font();
  font.setPointSizeF(9.0);
  p.setFont(font);
  const QFontMetrics fm = p.fontMetrics();
  const int pad = 6, line_h = fm.height();
  // Top left: what is shown.
  if (!lines.isEmpty()) {
    int w = 0;
    for (const QString& l : lines) w = std::max(w, fm.horizontalAdvance(l) + 4);
    // Leave room for the view's name on the right.
    w = std::min(w, width() - fm.horizontalAdvance(view_name(d.preset)) - 9 * pad);
    const QRect box(pad, pad, w + 2 * pad, static_cast<int>(lines.size()) * line_h + pad);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(10, 12, 16, 170));
    p.drawRoundedRect(box, 4, 4);
    p.setPen(QColor(225, 230, 238));
    for (int i = 0; i < lines.size(); ++i) {
      p.drawText(QRect(2 * pad, pad + pad / 2 + i * line_h, w, line_h),
                 Qt::AlignLeft | Qt::AlignVCenter, fm.elidedText(lines[i], Qt::ElideRight, w));
    }
  }
  // Top right: the view.
  const QString name = view_name(d.preset);
  const int name_w = fm.horizontalAdvance(name);
  const QRect name_box(width() - name_w - 3 * pad, pad, name_w + 2 * pad, line_h + pad / 2);
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(10, 12, 16, 170));
  p.drawRoundedRect(name_box, 4, 4);
  p.setPen(QColor(190, 198, 210));
  p.drawText(name_box, Qt::AlignCenter, name);
  // Bottom left: the legend (score ramp, chosen box, axes, opening).
  if (d.detection) {
    const int y = height() - pad - line_h;
    int x = 2 * pad;
    auto swatch = [&](const QColor& c, const QString& label) {
      p.setPen(Qt::NoPen);
      p.setBrush(c);
      p.drawRect(QRect(x, y + line_h / 2 - 4, 14, 8));
      x += 18;
      p.setPen(QColor(200, 206, 215));
      p.drawText(QRect(x, y, fm.horizontalAdvance(label) + 2, line_h), Qt::AlignVCenter, label);
      x += fm.horizontalAdvance(label) + 12;
    };
    QLinearGradient ramp(x, 0, x + 48, 0);
    ramp.setColorAt(0.0, qcolor(confidence_colour(0.0)));
    ramp.setColorAt(0.5, qcolor(confidence_colour(0.5)));
    ramp.setColorAt(1.0, qcolor(confidence_colour(1.0)));
    p.setPen(Qt::NoPen);
    p.setBrush(ramp);
    p.drawRect(QRect(x, y + line_h / 2 - 4, 48, 8));
    x += 52;
    p.setPen(QColor(200, 206, 215));
    const QString score = "score / best";
    p.drawText(QRect(x, y, fm.horizontalAdvance(score) + 2, line_h), Qt::AlignVCenter, score);
    x += fm.horizontalAdvance(score) + 12;
    swatch(qcolor(kChosenBoxColour), "chosen");
    swatch(qcolor(kOpeningColour), "opening");
    if (d.hinge_shown) swatch(qcolor(kHingeColour), "hinge");
    swatch(qcolor(kAxisColours[0]), "x");
    swatch(qcolor(kAxisColours[1]), "y");
    swatch(qcolor(kAxisColours[2]), "z");
  }
  p.restore();
}

void ModelView::setHudVisible(bool visible) {
  d_->hud = visible;
  update();
}

bool ModelView::hudVisible() const { return d_->hud; }

// --- mouse: a click without dragging picks a hypothesis; everything goes on to VTK as well

void ModelView::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton) d_->press_position = event->position().toPoint();
  beginInteraction();
  VtkView::mousePressEvent(event);
}

void ModelView::wheelEvent(QWheelEvent* event) {
  beginInteraction();
  d_->wheel_timer.start();
  VtkView::wheelEvent(event);
}

void ModelView::mouseReleaseEvent(QMouseEvent* event) {
  VtkView::mouseReleaseEvent(event);
  if (event->buttons() == Qt::NoButton) endInteraction();
  if (event->button() != Qt::LeftButton || !d_->press_position) return;
  const QPoint press = *d_->press_position;
  d_->press_position.reset();
  const QPoint release = event->position().toPoint();
  if ((release - press).manhattanLength() > kClickSlopPx) return;
  const int index = hypothesisAt(release);
  setSelectedHypothesis(index);
  if (index >= 0) Q_EMIT hypothesisPicked(index);
}

}  // namespace drawerbench::widgets
