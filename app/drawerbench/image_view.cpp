#include "app/drawerbench/image_view.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QResizeEvent>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace drawerbench::app {

namespace {

// A perceptual blue-green-yellow-red ramp for depth (near = red, far = blue), 0 = no depth.
QRgb depth_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4.0 * t - 3.0), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4.0 * t - 2.0), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4.0 * t - 1.0), 0.0, 1.0);
  return qRgb(static_cast<int>(255 * r), static_cast<int>(255 * g), static_cast<int>(255 * b));
}

}  // namespace

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
  auto* v = new QVBoxLayout(this);
  auto* bar = new QHBoxLayout;
  mode_ = new QComboBox;
  mode_->addItems({tr("colour"), tr("depth")});
  mask_ = new QCheckBox(tr("motion mask"));
  mask_->setChecked(true);
  bar->addWidget(mode_);
  bar->addWidget(mask_);
  bar->addStretch();
  v->addLayout(bar);
  label_ = new QLabel(tr("No demonstration."));
  label_->setAlignment(Qt::AlignCenter);
  label_->setMinimumSize(320, 240);
  label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Ignored);
  v->addWidget(label_, 1);
  connect(mode_, &QComboBox::currentIndexChanged, this,
          [this](int i) { setMode(i == 0 ? Mode::kColour : Mode::kDepth); });
  connect(mask_, &QCheckBox::toggled, this, &ImageView::setMotionMaskVisible);
}

QString ImageView::setDemonstration(const QString& dir) {
  try {
    auto meta = recording::read_demonstration_meta(dir.toStdString());
    if (meta.frames.empty()) return dir + ": the demonstration has no frames";
    first_ = recording::read_frame(dir.toStdString(), meta, 0);
    meta_ = std::move(meta);
    dir_ = dir;
    frame_ = 0;
    model_.reset();
    rebuild();
    return {};
  } catch (const std::exception& e) {
    return QString::fromStdString(e.what());
  }
}

void ImageView::setDemonstration(const QString& dir, const recording::DemonstrationMeta& meta,
                                 const recording::Frame& first) {
  meta_ = meta;
  first_ = first;
  dir_ = dir;
  frame_ = 0;
  model_.reset();
  rebuild();
}

void ImageView::setDetection(const vision::DetectionResult& model) {
  model_ = model;
  rebuild();
}

void ImageView::setFrame(int index) {
  if (!meta_ || index < 0 || index >= static_cast<int>(meta_->frames.size())) return;
  frame_ = index;
  rebuild();
}

void ImageView::setMode(Mode mode) {
  mode_value_ = mode;
  mode_->setCurrentIndex(mode == Mode::kColour ? 0 : 1);
  rebuild();
}

void ImageView::setMotionMaskVisible(bool visible) {
  mask_visible_ = visible;
  mask_->setChecked(visible);
  rebuild();
}

void ImageView::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (stale_) rebuild();
}

void ImageView::rebuild() {
  if (!meta_) return;
  // Hidden (another tab in front): decode when shown, not on every new frame or model.
  if (!isVisible()) {
    stale_ = true;
    return;
  }
  stale_ = false;
  recording::Frame f;
  try {
    f = frame_ == 0 ? *first_ : recording::read_frame(dir_.toStdString(), *meta_, frame_);
  } catch (const std::exception& e) {
    label_->setText(QString::fromStdString(e.what()));
    return;
  }
  QImage img(f.width, f.height, QImage::Format_RGB32);
  const double scale = meta_->depth_scale_m;
  double lo = 1e9, hi = 0.0;
  for (std::uint16_t d : f.depth) {
    if (d == 0) continue;
    lo = std::min(lo, d * scale);
    hi = std::max(hi, d * scale);
  }
  moving_ = 0;
  for (int y = 0; y < f.height; ++y) {
    auto* row = reinterpret_cast<QRgb*>(img.scanLine(y));
    for (int x = 0; x < f.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * f.width + x;
      QRgb c;
      if (mode_value_ == Mode::kColour) {
        c = qRgb(f.rgb[3 * i], f.rgb[3 * i + 1], f.rgb[3 * i + 2]);
      } else {
        c = f.depth[i] == 0
                ? qRgb(0, 0, 0)
                : depth_colour(1.0 - (f.depth[i] * scale - lo) / std::max(1e-6, hi - lo));
      }
      const std::uint16_t d0 = first_->depth[i];
      const bool moved = f.depth[i] != 0 && d0 != 0 && std::abs((f.depth[i] - d0) * scale) > 0.015;
      if (moved) {
        ++moving_;
        if (mask_visible_) c = qRgb((qRed(c) + 255) / 2, qGreen(c) / 2, (qBlue(c) + 255) / 2);
      }
      row[x] = c;
    }
  }
  if (model_ && model_->cls != vision::ArticulationClass::kUnknown) {
    // The front's rectangle at this frame's state, projected with the intrinsics.
    Eigen::Matrix4d T = model_->T_C_A;
    const auto& k = meta_->intrinsics;
    if (frame_ < static_cast<int>(model_->states_m.size())) {
      T.block<3, 1>(0, 3) += model_->opening_direction_C.normalized() * model_->states_m[frame_];
    }
    const double w = model_->width_m / 2, h = model_->height_m / 2;
    const Eigen::Vector3d corners[4] = {{0, -w, -h}, {0, w, -h}, {0, w, h}, {0, -w, h}};
    QPolygonF poly;
    bool ok = true;
    for (const auto& c : corners) {
      const Eigen::Vector3d p = T.block<3, 3>(0, 0) * c + T.block<3, 1>(0, 3);
      if (p.z() <= 0.01) ok = false;
      poly << QPointF(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
    }
    if (ok) {
      QPainter painter(&img);
      painter.setRenderHint(QPainter::Antialiasing);
      painter.setPen(QPen(QColor(0, 230, 255), 3));
      painter.drawPolygon(poly);
      if (model_->handle_C) {
        const Eigen::Vector3d& hp = *model_->handle_C;
        painter.setPen(QPen(QColor(255, 140, 0), 3));
        painter.drawEllipse(QPointF(k.fx * hp.x() / hp.z() + k.cx, k.fy * hp.y() / hp.z() + k.cy),
                            8, 8);
      }
    }
  }
  image_ = img;
  label_->setPixmap(QPixmap::fromImage(img).scaled(label_->size(), Qt::KeepAspectRatio,
                                                   Qt::SmoothTransformation));
}

}  // namespace drawerbench::app
