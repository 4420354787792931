// SPDX-License-Identifier: MIT
#include "image_cli.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "atomic_file.h"
#include "case_file.h"
#include "regimes/image_io.h"
#include "regimes/mask_compare.h"
#include "render/png_io.h"

namespace discsim {

namespace fs = std::filesystem;

namespace {

constexpr double kC = 0.5 * (kCanonicalSize - 1);

std::string format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

/// "12.3" or "-" for NaN.
std::string deg(double v) { return std::isfinite(v) ? format("%.1f", v) : std::string("-"); }

/// The discsim.* text chunks of a PNG (null when not a PNG or none).
nlohmann::json pngMetadata(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint8_t sig[8] = {};
  in.read(reinterpret_cast<char*>(sig), 8);
  if (!isPngSignature(sig, static_cast<std::size_t>(in.gcount()))) return nullptr;
  std::vector<render::TextChunk> text;
  try {
    render::readPng(path, &text);
  } catch (const std::exception&) {
    return nullptr;  // OpenCV decoded it; its text is simply not available
  }
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, value] : text) {
    if (key.rfind("discsim.", 0) != 0 || key == "discsim.case") continue;
    const std::string name = key.substr(8);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end != value.c_str() && *end == '\0' && std::isfinite(v))
      j[name] = v;
    else
      j[name] = value;
  }
  return j.empty() ? nlohmann::json(nullptr) : j;
}

nlohmann::json circleJson(const DiscCircle& c) {
  return {{"cx_px", c.cx}, {"cy_px", c.cy}, {"r_px", c.r}};
}

/// The canonical image with the bed's contour (colour), the flying beads and the disc circle.
cv::Mat annotated(const ImageClassification& c, const cv::Scalar& colour) {
  cv::Mat img = c.segmentation.canonical.clone();
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(c.segmentation.bed.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(img, contours, -1, colour, 2, cv::LINE_AA);
  img.setTo(cv::Scalar(255, 128, 0), c.segmentation.flying);
  cv::circle(img, cv::Point2d(kC, kC), kCanonicalRadius, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  const double dep = c.regime.angles.departureFromLowestDeg * M_PI / 180.0;
  if (std::isfinite(dep)) {
    const cv::Point2d p(kC + kCanonicalRadius * std::sin(dep),
                        kC + kCanonicalRadius * std::cos(dep));
    cv::circle(img, p, 6, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
  }
  return img;
}

void text(cv::Mat& img, const std::string& s, int x, int y, double size = 0.5,
          const cv::Scalar& colour = cv::Scalar(235, 235, 235)) {
  cv::putText(img, s, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, size, colour, 1, cv::LINE_AA);
}

render::Image toRgba(const cv::Mat& bgr) {
  render::Image out(bgr.cols, bgr.rows);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      std::uint8_t* q = out.at(x, y);
      q[0] = p[2];
      q[1] = p[1];
      q[2] = p[0];
      q[3] = 255;
    }
  return out;
}

void requireDirectory(const std::string& dir, const char* option) {
  if (!fs::is_directory(dir))
    throw InputError(std::string(option) + " " + dir + ": no such directory");
}

void writeJson(const fs::path& path, const nlohmann::json& j) {
  writeFileAtomically(path, [&](std::ostream& o) { o << j.dump(2) << "\n"; });
}

std::vector<std::string> describe(const ImageReport& r) {
  const ImageRegime& g = r.c.regime;
  return {format("label %s (margin %.2f)", std::string(regimeName(g.label)).c_str(), g.margin),
          "departure " + deg(g.angles.departureFromLowestDeg) + " deg from the lowest point",
          "surface " + deg(g.angles.surfaceAngleDeg) + " deg, wetted arc " +
              deg(g.angles.wettedArcDeg) + " deg"};
}

}  // namespace

ImageReport classifyImageFile(const ImageInput& input, const std::string& prefix) {
  ImageReport report;
  const cv::Mat bgr = loadImageFile(input.path);
  report.width = bgr.cols;
  report.height = bgr.rows;
  report.metadata = pngMetadata(input.path);
  if (report.metadata.is_object() && report.metadata.contains("view") &&
      report.metadata["view"] != "front")
    throw InputError(input.path + ": a discsim render of the " +
                     report.metadata["view"].get<std::string>() +
                     " view; classify and compare need a front view (discsim render --view front)");
  ImageClassifyOptions options;
  if (!std::isfinite(input.downDeg) || std::abs(input.downDeg) > 360.0)
    throw InputError(prefix + "down " + format("%g", input.downDeg) +
                     ": the image direction of the lowest rim point must be in [-360, 360] deg");
  options.downDeg = input.downDeg;
  if (input.disc) {
    const DiscCircle d = parseDiscCircle(*input.disc, prefix + "disc");
    const int longer = std::max(bgr.cols, bgr.rows);
    if (d.cx < 0 || d.cy < 0 || d.cx > bgr.cols - 1 || d.cy > bgr.rows - 1)
      throw InputError(prefix + "disc " + *input.disc + ": the centre must be inside the image (" +
                       format("x in [0, %d], y in [0, %d] px", bgr.cols - 1, bgr.rows - 1) + ")");
    if (d.r < 16 || d.r > 2.0 * longer)
      throw InputError(prefix + "disc " + *input.disc +
                       format(": the radius must be in [16, %d] px", 2 * longer));
    options.disc = d;
  }
  if (input.rotation == "ccw") {
    options.rotation = Rotation::Ccw;
    report.rotationSource = prefix + "rotation";
  } else if (input.rotation == "cw") {
    options.rotation = Rotation::Cw;
    report.rotationSource = prefix + "rotation";
  } else if (input.rotation == "auto") {
    if (report.metadata.is_object() && report.metadata.contains("speed_rpm") &&
        report.metadata["speed_rpm"].is_number()) {
      // discsim's front view: Omega > 0 (RS >= 0) turns counter-clockwise in the image.
      options.rotation =
          report.metadata["speed_rpm"].get<double>() >= 0 ? Rotation::Ccw : Rotation::Cw;
      report.rotationSource = "png metadata (discsim front view, RS >= 0: ccw)";
    } else {
      report.rotationSource = "inferred from the bed's shift towards the rising side";
    }
  } else {
    throw InputError(prefix + "rotation " + input.rotation + ": ccw, cw or auto");
  }
  try {
    report.c = classifyImage(bgr, options);
  } catch (const std::invalid_argument& e) {
    throw InputError(input.path + ": " + e.what());
  }
  return report;
}

nlohmann::json imageReportJson(const ImageReport& r) {
  const ImageClassification& c = r.c;
  const ImageFeatures& f = c.regime.features;
  const ImageAngles& a = c.regime.angles;
  nlohmann::json j;
  j["image"] = nullptr;
  j["width_px"] = r.width;
  j["height_px"] = r.height;
  j["label"] = std::string(regimeName(c.regime.label));
  j["margin"] = c.regime.margin;
  j["note"] =
      "one image has no time and no wall speed: slipping and slumping look like rolling and are "
      "reported as rolling; the particle classifier (discsim classify RUN_DIR) tells them apart";
  nlohmann::json disc = circleJson(c.frame.disc);
  disc["source"] = c.detection ? "detected" : "--disc";
  if (c.detection) {
    disc["outline"] = circleJson(c.detection->outline);
    disc["inner_edge"] = c.detection->innerEdge;
    disc["support"] = c.detection->support;
  }
  j["disc"] = disc;
  j["down_deg"] = c.frame.downDeg;
  j["rotation"] = rotationName(c.frame.rotation);
  j["rotation_source"] = r.rotationSource;
  j["rotation_ambiguous"] = c.rotationAmbiguous;
  j["angles"] = {{"departure_angle_deg", a.departureFromLowestDeg},
                 {"departure_angle_from_horizontal_deg", a.departureFromHorizontalDeg},
                 {"arc_start_deg", a.arcStartDeg},
                 {"wetted_arc_deg", a.wettedArcDeg},
                 {"surface_angle_deg", a.surfaceAngleDeg},
                 {"ring", a.ring}};
  j["features"] = {{"bed_fraction", f.bedFraction},
                   {"rim_coverage", f.rimCoverage},
                   {"flying_area", f.flyingArea},
                   {"flying_blobs", f.flyingBlobs},
                   {"dilute_area", f.diluteArea},
                   {"thrown_area", f.thrownArea},
                   {"surface_bend", f.surfaceBend},
                   {"surface_roughness", f.surfaceRoughness},
                   {"centroid_x", f.centroidX},
                   {"centroid_y", f.centroidY},
                   {"texture_contrast", c.segmentation.contrast},
                   {"texture_threshold", c.segmentation.threshold}};
  j["thresholds"] = {{"ring_rim_coverage", kRingCoverage},
                     {"thrown_area", kThrownMin},
                     {"surface_bend", kBendMin}};
  j["conventions"] =
      "angles in degrees; phi from the lowest rim point, positive in the direction of rotation; "
      "departure_angle_from_horizontal = departure - 90; surface angle against the in-plane "
      "horizontal, positive rising in the direction of rotation";
  j["png_metadata"] = r.metadata;
  return j;
}

ImageCli::ImageCli(CLI::App& app) {
  const std::string conventions =
      "\nConventions (as regimes/departure_angle.h): phi is the polar angle seen from the disc "
      "centre, 0 at the lowest rim point, positive in the direction of rotation; the departure "
      "angle is the leading end of the bed's arc on the rim, from the lowest point (deg), "
      "departure_angle_from_horizontal = departure - 90; the surface angle is the free "
      "surface's flat part against the in-plane horizontal (deg, positive rising in the "
      "direction of rotation); the wetted arc is the rim covered by the bed (deg).\n"
      "Labels: rolling (flat surface), cascading (kidney-shaped surface), cataracting (beads "
      "in flight), centrifuging (a ring on the rim). One image cannot tell slipping or "
      "slumping from rolling (no time, no wall speed): they are reported as rolling.\n"
      "The disc: detected (the pan's outline by a Hough transform, then the edge of its base "
      "inside it), or --disc cx,cy,r in pixels (x right, y down from the top-left pixel's "
      "centre). --down DEG: the image direction of the lowest rim point, from straight down, "
      "positive counter-clockwise in the image (0 = at the bottom, as in discsim's front "
      "views; 90 = at the right). --rotation: the direction the pan turns as seen in the "
      "image; auto = from a discsim PNG's RS (ccw), else inferred from the bed's shift: the "
      "bed is carried up on the rising side, so it lies to that side of the lowest point.\n"
      "Errors (exit code 2): not an image, no disc found, no bed found, option out of range.\n";
  auto addFrame = [](CLI::App* a, ImageInput& in, const std::string& prefix) {
    a->add_option("--" + prefix + "disc", in.disc,
                  "the disc's circle cx,cy,r in pixels (default: detected)");
    a->add_option("--" + prefix + "down", in.downDeg,
                  "image direction of the lowest rim point, deg from straight down, + "
                  "counter-clockwise, in [-360, 360]")
        ->capture_default_str();
    a->add_option("--" + prefix + "rotation", in.rotation,
                  "direction of rotation as seen in the image: ccw, cw or auto")
        ->check(CLI::IsMember({"ccw", "cw", "auto"}))
        ->capture_default_str();
  };
  classifyApp_ = app.add_subcommand(
      "classify",
      "Flow regime of a run directory (particles) or of a front-view image (PNG or JPEG: a "
      "render or a photograph): label, margin, features, departure, surface angle, wetted arc");
  classifyApp_->add_option("target", classify_.path, "run directory or image file")->required();
  addFrame(classifyApp_, classify_, "");
  classifyApp_->add_option("--json", classifyJson_, "also write the JSON to this file");
  classifyApp_->add_option("-o,--out", classifyOut_,
                           "directory (existing) to write classify.json and classify.png (the "
                           "disc-normalised image with the bed's contour) into");
  classifyApp_->footer(conventions +
                       "The JSON goes to stdout.\nExamples:\n  discsim classify "
                       "runs/centre-30rpm/front-photo.png\n  discsim classify photo.jpg --disc "
                       "812,604,540 --down 3 --rotation cw -o out/\n");

  compareApp_ = app.add_subcommand(
      "compare",
      "Compare a photograph of a pan with a simulation (a run directory's front-photo.png or "
      "an image): bed-mask IoU in disc-normalised coordinates, departure- and surface-angle "
      "differences, regime agreement; writes compare.json and compare.png");
  compareApp_->add_option("--photo", photo_.path, "the photograph (PNG or JPEG)")->required();
  compareApp_
      ->add_option("--sim", sim_.path,
                   "run directory (its front-photo.png and summary.json) or image")
      ->required();
  addFrame(compareApp_, photo_, "photo-");
  addFrame(compareApp_, sim_, "sim-");
  compareApp_
      ->add_option("-o,--out", compareOut_, "existing directory for compare.json and compare.png")
      ->capture_default_str();
  compareApp_->footer(
      conventions +
      "IoU: both bed masks resampled to the unit disc with the lowest point down and the "
      "rotation counter-clockwise. Differences are simulation - photo (deg). compare.png: "
      "photo | simulation | overlay of the two bed contours, in the disc-normalised frame.\n"
      "Example:\n  discsim compare --photo lab/ai50-rs40.jpg --sim runs/ai50-rs40 -o cmp/\n");
}

bool ImageCli::classifyParsed() const { return classifyApp_ && classifyApp_->parsed(); }
bool ImageCli::compareParsed() const { return compareApp_ && compareApp_->parsed(); }

int ImageCli::run(std::ostream& out) const {
  if (classifyParsed()) return runClassify(out);
  if (compareParsed()) return runCompare(out);
  return 0;
}

int ImageCli::runClassify(std::ostream& out) const {
  if (!classifyJson_.empty()) {
    const fs::path parent = fs::path(classifyJson_).parent_path();
    if (!parent.empty() && !fs::is_directory(parent))
      throw InputError("--json " + classifyJson_ + ": directory " + parent.string() +
                       " does not exist");
  }
  if (!classifyOut_.empty()) requireDirectory(classifyOut_, "-o");
  const ImageReport report = classifyImageFile(classify_, "--");
  nlohmann::json j = imageReportJson(report);
  j["image"] = classify_.path;
  if (!classifyOut_.empty()) {
    cv::Mat img = annotated(report.c, cv::Scalar(0, 0, 255));
    int y = 18;
    for (const std::string& line : describe(report)) {
      text(img, line, 8, y);
      y += 18;
    }
    render::writePng(fs::path(classifyOut_) / "classify.png", toRgba(img),
                     {{"Software", "discsim"}, {"Title", "discsim classify " + classify_.path}});
    writeJson(fs::path(classifyOut_) / "classify.json", j);
  }
  if (!classifyJson_.empty()) writeJson(classifyJson_, j);
  out << j.dump(2) << "\n";
  return 0;
}

int ImageCli::runCompare(std::ostream& out) const {
  requireDirectory(compareOut_, "-o");
  ImageInput sim = sim_;
  std::optional<std::string> particleLabel;
  if (fs::is_directory(sim_.path)) {
    const fs::path run(sim_.path);
    sim.path = (run / "front-photo.png").string();
    if (!fs::exists(sim.path))
      throw InputError("--sim " + sim_.path + ": " + sim.path +
                       " is missing (a finished discsim run writes it unless --no-images)");
    if (fs::exists(run / "summary.json")) {
      std::ifstream in(run / "summary.json");
      try {
        const nlohmann::json s = nlohmann::json::parse(in);
        if (s.contains("regime") && s["regime"].is_object() && s["regime"].contains("label") &&
            s["regime"]["label"].is_string())
          particleLabel = s["regime"]["label"].get<std::string>();
      } catch (const nlohmann::json::exception& e) {
        throw InputError((run / "summary.json").string() + ": " + e.what());
      }
    }
  }
  const ImageReport photo = classifyImageFile(photo_, "--photo-");
  const ImageReport simulation = classifyImageFile(sim, "--sim-");
  const MaskComparison cmp = compareClassifications(photo.c, simulation.c);

  nlohmann::json j;
  j["photo"] = imageReportJson(photo);
  j["photo"]["image"] = photo_.path;
  j["sim"] = imageReportJson(simulation);
  j["sim"]["image"] = sim.path;
  j["iou"] = cmp.iou;
  j["departure_diff_deg"] = cmp.departureDiffDeg;
  j["surface_angle_diff_deg"] = cmp.surfaceDiffDeg;
  j["wetted_arc_diff_deg"] = cmp.wettedArcDiffDeg;
  j["regime_agree"] = cmp.regimeAgree;
  j["photo_label"] = std::string(regimeName(photo.c.regime.label));
  j["sim_label"] = std::string(regimeName(simulation.c.regime.label));
  j["sim_particle_label"] = particleLabel ? nlohmann::json(*particleLabel) : nlohmann::json();
  j["differences"] = "simulation - photo (deg); IoU of the bed masks in the disc-normalised frame";

  // Figure: photo | simulation | overlay, each panel the disc-normalised image.
  const cv::Scalar photoColour(0, 140, 255), simColour(255, 220, 0);
  const int top = 34, below = 78, n = kCanonicalSize;
  cv::Mat fig(top + n + below, 3 * n, CV_8UC3, cv::Scalar(20, 20, 20));
  annotated(photo.c, photoColour).copyTo(fig(cv::Rect(0, top, n, n)));
  annotated(simulation.c, simColour).copyTo(fig(cv::Rect(n, top, n, n)));
  cv::Mat overlay(n, n, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::circle(overlay, cv::Point2d(kC, kC), kCanonicalRadius, cv::Scalar(200, 200, 200), 1,
             cv::LINE_AA);
  for (const auto& [mask, colour] : {std::pair{photo.c.segmentation.bed, photoColour},
                                     std::pair{simulation.c.segmentation.bed, simColour}}) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(overlay, contours, -1, colour, 2, cv::LINE_AA);
  }
  overlay.copyTo(fig(cv::Rect(2 * n, top, n, n)));
  text(fig, "photo: " + fs::path(photo_.path).filename().string(), 8, 22, 0.55, photoColour);
  text(fig, "simulation: " + fs::path(sim.path).filename().string(), n + 8, 22, 0.55, simColour);
  text(fig, "bed contours:", 2 * n + 8, 22, 0.55);
  text(fig, "photo", 2 * n + 138, 22, 0.55, photoColour);
  text(fig, "simulation", 2 * n + 198, 22, 0.55, simColour);
  int y = top + n + 20;
  for (const std::string& line : describe(photo)) {
    text(fig, line, 8, y);
    y += 20;
  }
  y = top + n + 20;
  for (std::string line : describe(simulation)) {
    text(fig, line, n + 8, y);
    y += 20;
  }
  y = top + n + 20;
  text(fig, format("IoU %.3f   regimes %s", cmp.iou, cmp.regimeAgree ? "agree" : "differ"),
       2 * n + 8, y);
  text(fig, "sim - photo: departure " + deg(cmp.departureDiffDeg) + " deg", 2 * n + 8, y + 20);
  text(fig,
       "surface " + deg(cmp.surfaceDiffDeg) + " deg, wetted arc " + deg(cmp.wettedArcDiffDeg) +
           " deg",
       2 * n + 8, y + 40);

  const fs::path dir(compareOut_);
  render::writePng(dir / "compare.png", toRgba(fig),
                   {{"Software", "discsim"}, {"Title", "discsim compare"}});
  writeJson(dir / "compare.json", j);
  out << format(
      "IoU %.3f, departure %s deg (photo %s, sim %s), surface %s deg, regimes %s "
      "(photo %s, sim %s)\nwrote %s and %s\n",
      cmp.iou, deg(cmp.departureDiffDeg).c_str(),
      deg(photo.c.regime.angles.departureFromLowestDeg).c_str(),
      deg(simulation.c.regime.angles.departureFromLowestDeg).c_str(),
      deg(cmp.surfaceDiffDeg).c_str(), cmp.regimeAgree ? "agree" : "differ",
      std::string(regimeName(photo.c.regime.label)).c_str(),
      std::string(regimeName(simulation.c.regime.label)).c_str(), (dir / "compare.json").c_str(),
      (dir / "compare.png").c_str());
  return 0;
}

}  // namespace discsim
