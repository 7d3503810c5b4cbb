#pragma once
// Colours that stay readable on light and dark desktop palettes: the workflow's step states and
// the panels' success and failure texts are darker shades on a light palette and lighter ones
// on a dark palette (each at least 4.5:1 against the palette's base, WCAG AA for normal text).

#include <QColor>
#include <QPalette>
#include <QString>

namespace drawerbench::app {

enum class Tone { kGood, kBad, kBusy, kWaiting };

// True when the palette's window colour is dark (its lightness below the middle).
bool is_dark(const QPalette& palette);
// The tone's colour for text on the palette's base.
QColor tone_colour(Tone tone, const QPalette& palette);
// "QLabel { color: #rrggbb; }" (bold when asked) for the tone on this palette.
QString tone_style(Tone tone, const QPalette& palette, bool bold = false);
// WCAG 2 contrast ratio between two colours (1 to 21).
double contrast_ratio(const QColor& a, const QColor& b);

}  // namespace drawerbench::app
