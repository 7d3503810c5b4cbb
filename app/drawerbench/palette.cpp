#include "app/drawerbench/palette.hpp"

#include <algorithm>
#include <cmath>

namespace drawerbench::app {

namespace {

double linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

double luminance(const QColor& c) {
  return 0.2126 * linear(c.redF()) + 0.7152 * linear(c.greenF()) + 0.0722 * linear(c.blueF());
}

}  // namespace

bool is_dark(const QPalette& palette) { return palette.color(QPalette::Window).lightness() < 128; }

QColor tone_colour(Tone tone, const QPalette& palette) {
  const bool dark = is_dark(palette);
  switch (tone) {
    case Tone::kGood:
      return dark ? QColor(129, 199, 132) : QColor(46, 125, 50);
    case Tone::kBad:
      return dark ? QColor(239, 154, 154) : QColor(198, 40, 40);
    case Tone::kBusy:
      return dark ? QColor(255, 183, 77) : QColor(176, 96, 0);
    case Tone::kWaiting:
      return dark ? QColor(100, 181, 246) : QColor(21, 101, 192);
  }
  return palette.color(QPalette::Text);
}

QString tone_style(Tone tone, const QPalette& palette, bool bold) {
  return QString("QLabel { color: %1;%2 }")
      .arg(tone_colour(tone, palette).name(), bold ? " font-weight: bold;" : "");
}

double contrast_ratio(const QColor& a, const QColor& b) {
  const double la = luminance(a), lb = luminance(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

}  // namespace drawerbench::app
