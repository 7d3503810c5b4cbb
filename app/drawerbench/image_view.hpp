#pragma once
// The image view: one frame of a demonstration as colour or as depth (colour-mapped), with the
// detected front projected onto it (the box at the frame's state) and the motion mask (pixels
// whose depth changed by more than 1.5 cm since frame 0) tinted magenta.

#include <QImage>
#include <QWidget>
#include <optional>

#include "core/recording/demonstration.hpp"
#include "core/vision/detector.hpp"

class QComboBox;
class QCheckBox;
class QLabel;

namespace drawerbench::app {

class ImageView : public QWidget {
  Q_OBJECT
 public:
  enum class Mode { kColour, kDepth };
  explicit ImageView(QWidget* parent = nullptr);
  // "" or the error naming the file.
  QString setDemonstration(const QString& dir);
  // Already read (the first frame decoded elsewhere); nothing is read here until shown.
  void setDemonstration(const QString& dir, const recording::DemonstrationMeta& meta,
                        const recording::Frame& first);
  void setDetection(const vision::DetectionResult& model);
  void setFrame(int index);
  void setMode(Mode mode);
  void setMotionMaskVisible(bool visible);
  QImage image() const { return image_; }  // what is shown (built when visible)
  int movingPixels() const { return moving_; }

 protected:
  void showEvent(QShowEvent* event) override;

 private:
  void rebuild();
  bool stale_ = false;
  QLabel* label_;
  QComboBox* mode_;
  QCheckBox* mask_;
  QString dir_;
  std::optional<recording::DemonstrationMeta> meta_;
  std::optional<recording::Frame> first_;
  std::optional<vision::DetectionResult> model_;
  int frame_ = 0;
  Mode mode_value_ = Mode::kColour;
  bool mask_visible_ = true;
  QImage image_;
  int moving_ = 0;
};

}  // namespace drawerbench::app
