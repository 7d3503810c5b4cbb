#include "app/drawerbench/report.hpp"

#include <QFileInfo>
#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QPdfWriter>
#include <QSaveFile>
#include <QTemporaryDir>
#include <QTextDocument>
#include <QTextStream>
#include <QUrl>
#include <cmath>

#include "widgets/force_plot.hpp"

namespace drawerbench::app {

namespace {

QString esc(const QString& s) { return s.toHtmlEscaped().replace("\n", "<br>"); }

QString row(const QString& k, const QString& v) {
  return "<tr><td><b>" + esc(k) + "</b></td><td>" + esc(v) + "</td></tr>";
}

QString yes(bool b) { return b ? QStringLiteral("yes") : QStringLiteral("no"); }

// CSV field: quoted when it holds a comma, a quote or a line break.
QString csv(const QString& s) {
  if (!s.contains(',') && !s.contains('"') && !s.contains('\n')) return s;
  QString t = s;
  t.replace("\"", "\"\"");
  return "\"" + t + "\"";
}

}  // namespace

QString write_trial_report(const QString& path, const TrialReport& r) {
  const QJsonObject o = QJsonDocument::fromJson(r.summary_json.toUtf8()).object();
  if (o.isEmpty()) return path + ": no trial result to report (the trial has not finished)";
  const QJsonObject ph = o["phases"].toObject();
  QString html = "<h1>DrawerBench trial report</h1>";
  html += "<p>" + esc(r.trial_folder) + "</p>";
  html += "<h2>Result</h2><table cellspacing=4>";
  html += row("result", o["success"].toBool() ? "SUCCESS" : "FAILED");
  html += row("detection", yes(ph["detection"].toBool()));
  html += row("robot protection", yes(ph["robot_protection"].toBool()));
  html += row("opening/closing", yes(ph["open_close"].toBool()));
  html += row("comment", o["comment"].toString());
  if (o["door"].toBool()) {
    html += row("opening planned / achieved",
                QString("%1 / %2 deg")
                    .arg(o["opening_planned_rad"].toDouble() * 180.0 / M_PI, 0, 'f', 1)
                    .arg(o["opening_achieved_rad"].toDouble() * 180.0 / M_PI, 0, 'f', 1));
  } else {
    html += row("opening planned / achieved / seen",
                QString("%1 / %2 / %3 m")
                    .arg(o["opening_planned_m"].toDouble(), 0, 'f', 3)
                    .arg(o["opening_achieved_m"].toDouble(), 0, 'f', 3)
                    .arg(o["opening_seen_m"].toDouble(), 0, 'f', 3));
  }
  html += row("lateral force (peak / RMS)", QString("%1 / %2 N")
                                                .arg(o["peak_lateral_n"].toDouble(), 0, 'f', 2)
                                                .arg(o["rms_lateral_n"].toDouble(), 0, 'f', 2));
  html += row("peak axial force", QString("%1 N").arg(o["peak_axial_n"].toDouble(), 0, 'f', 2));
  html += row("duration", QString("%1 s").arg(o["seconds"].toDouble(), 0, 'f', 1));
  html += row("force log", o["force_log"].toString());
  html += row("events", o["events"].toString());
  html += "</table>";
  html += "<h2>Cell</h2><table cellspacing=4>";
  html += row("scenario", r.settings.scenario + ", part " + r.settings.part);
  html += row("seed / fault", QString("%1 / %2").arg(r.settings.seed).arg(r.settings.fault));
  html += row("watchdog", QString("lateral %1 N, axial %2 N")
                              .arg(r.settings.lateral_limit_n)
                              .arg(r.settings.axial_limit_n));
  html += "</table>";
  html += "<h2>Model</h2><p>" + esc(r.model) + "</p>";
  html += "<h2>Calibration</h2><pre>" + esc(r.calibration) + "</pre>";
  html += "<p><b>TCP to gripper:</b></p><pre>" + esc(r.tcp_to_gripper) + "</pre>";
  if (r.plan) {
    const planning::TrialPlan& p = r.plan->plan;
    html += "<h2>Plan</h2><p>" +
            esc(p.feasible ? "feasible" : "refused: " + QString::fromStdString(p.failure)) + "</p>";
    html += "<p>" +
            esc(QString("%1 opening waypoints, %2 closing; opening %3 m in steps of %4 m")
                    .arg(p.opening.size())
                    .arg(p.closing.size())
                    .arg(p.opening_m, 0, 'f', 3)
                    .arg(p.step_m, 0, 'f', 3)) +
            "</p><ul>";
    for (const auto& c : p.checks) html += "<li>" + esc(QString::fromStdString(c)) + "</li>";
    html += "</ul>";
  }
  QTextDocument doc;
  QTemporaryDir tmp;
  if (r.plot != nullptr && tmp.isValid()) {
    const QString png = tmp.filePath("force.png");
    if (r.plot->exportImage(png, 1400, 800).isEmpty()) {
      doc.addResource(QTextDocument::ImageResource, QUrl("force.png"), QImage(png));
      html += "<h2>Forces</h2><img src=\"force.png\" width=640>";
    }
  }
  doc.setHtml(html);
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly))
    return path + ": cannot write the report (" + file.errorString() + ")";
  {
    QPdfWriter pdf(&file);
    pdf.setTitle("DrawerBench trial report");
    pdf.setCreator("DrawerBench");
    pdf.setPageSize(QPageSize(QPageSize::A4));
    pdf.setResolution(150);
    doc.setPageSize(QSizeF(pdf.width(), pdf.height()));
    doc.print(&pdf);
  }
  if (!file.commit()) return path + ": cannot write the report (" + file.errorString() + ")";
  return {};
}

QString write_campaign_table(const QString& path,
                             const std::vector<workflow::Workspace::TrialRow>& trials) {
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly | QIODevice::Text))
    return path + ": cannot write the table (" + file.errorString() + ")";
  QTextStream out(&file);
  out << "id,created_utc,folder,scenario,seed,detection,robot_protection,open_close,success,"
         "opening_m,peak_lateral_n,rms_lateral_n,duration_s,comment\n";
  int det = 0, prot = 0, oc = 0, full = 0;
  for (const auto& t : trials) {
    const bool success = t.detection && t.robot_protection && t.open_close;
    det += t.detection;
    prot += t.robot_protection;
    oc += t.open_close;
    full += success;
    out << t.id << "," << csv(QString::fromStdString(t.created_utc)) << ","
        << csv(QString::fromStdString(t.folder)) << "," << csv(QString::fromStdString(t.scenario))
        << "," << t.seed << "," << yes(t.detection) << "," << yes(t.robot_protection) << ","
        << yes(t.open_close) << "," << yes(success) << "," << t.opening_m << "," << t.peak_lateral_n
        << "," << t.rms_lateral_n << "," << t.duration_s << ","
        << csv(QString::fromStdString(t.comment)) << "\n";
  }
  // The thesis's table 6.2 as comment lines under the rows.
  const double n = trials.empty() ? 1.0 : static_cast<double>(trials.size());
  out << "# totals: " << trials.size() << " trials; detection " << det << " ("
      << QString::number(100.0 * det / n, 'f', 1) << " %), robot protection " << prot << " ("
      << QString::number(100.0 * prot / n, 'f', 1) << " %), opening/closing " << oc << " ("
      << QString::number(100.0 * oc / n, 'f', 1) << " %), full success " << full << " ("
      << QString::number(100.0 * full / n, 'f', 1) << " %)\n";
  out.flush();
  if (!file.commit()) return path + ": cannot write the table (" + file.errorString() + ")";
  return {};
}

}  // namespace drawerbench::app
