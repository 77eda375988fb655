#include "report.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "tools/frame_io.h"
#include "tools/svg_plot.h"

namespace mcnr {
namespace {

uint8_t srgb8(float v) {
    v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    return uint8_t(std::lround(v * 255.0f));
}

// Black -> red -> yellow -> white, for t in [0, 1].
void heat(float t, uint8_t* rgb) {
    t = std::clamp(t, 0.0f, 1.0f);
    rgb[0] = uint8_t(std::lround(255.0f * std::min(1.0f, 3.0f * t)));
    rgb[1] = uint8_t(std::lround(255.0f * std::clamp(3.0f * t - 1.0f, 0.0f, 1.0f)));
    rgb[2] = uint8_t(std::lround(255.0f * std::clamp(3.0f * t - 2.0f, 0.0f, 1.0f)));
}

std::string sideBySideName(int frame) {
    char name[64];
    std::snprintf(name, sizeof name, "side_by_side_%04d.png", frame);
    return name;
}

}  // namespace

void writeSideBySide(const std::string& dir, int frame, const Frame& noisy, const Frame& final,
                     const Frame& reference) {
    const std::string path = (std::filesystem::path(dir) / sideBySideName(frame)).string();
    const int w = reference.width, h = reference.height, gap = 2, panels = 5;
    const int stripW = panels * w + (panels - 1) * gap;
    std::vector<uint8_t> px(size_t(stripW) * h * 3, 40);
    // The error heat map is |final - reference| in luminance, scaled to the 99th percentile of
    // the noisy frame's error: white is as bad as the worst of the noise was, and a frame
    // whose error came down looks darker (scaled to its own error, every map would look alike).
    std::vector<float> err(size_t(w) * h), noisyErr(size_t(w) * h);
    for (size_t i = 0; i < err.size(); ++i) {
        const glm::vec3 d = final.beauty[i] - reference.beauty[i];
        const glm::vec3 dn = noisy.beauty[i] - reference.beauty[i];
        err[i] = std::fabs(d.x + d.y + d.z) / 3.0f;
        noisyErr[i] = std::fabs(dn.x + dn.y + dn.z) / 3.0f;
    }
    std::nth_element(noisyErr.begin(), noisyErr.begin() + noisyErr.size() * 99 / 100,
                     noisyErr.end());
    const float scale = std::max(noisyErr[noisyErr.size() * 99 / 100], 1e-6f);
    const std::vector<uint32_t>& extra = final.sampleCount;  // > 0: supersampled
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            auto at = [&](int panel) {
                return &px[(size_t(y) * stripW + size_t(panel * (w + gap) + x)) * 3];
            };
            const Frame* images[3] = {&noisy, &final, &reference};
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c) at(k)[c] = srgb8(images[k]->beauty[i][c]);
            heat(err[i] / scale, at(3));
            const uint8_t m = extra.empty() || extra[i] == 0 ? 0 : 255;
            at(4)[0] = at(4)[1] = at(4)[2] = m;
        }
    writePng(path, stripW, h, 3, px);
}

namespace {

const RegionFigures* regionOf(const ReportFrame& r, Region region) {
    for (const RegionFigures& g : r.regions)
        if (g.region == region) return &g;
    return nullptr;
}

std::string svgPlot(const std::vector<ReportFrame>& frames) {
    // Whole-frame SNR per reference frame for the noisy, denoised and final images, and brute
    // force with as many rays as mcnr.
    std::vector<PlotSeries> series = {{"noisy", "#c0392b", "", {}},
                                      {"denoised", "#2980b9", "", {}},
                                      {"final (mcnr)", "#27ae60", "", {}},
                                      {"brute force, equal rays", "#7f8c8d", "4 3", {}}};
    for (const ReportFrame& r : frames) {
        const RegionFigures* all = regionOf(r, Region::All);
        if (!all) continue;
        series[0].points.emplace_back(r.frame, all->snrNoisy);
        series[1].points.emplace_back(r.frame, all->snrDenoised);
        series[2].points.emplace_back(r.frame, all->snrFinal);
        if (r.bruteSpp > 0) series[3].points.emplace_back(r.frame, all->snrBrute);
    }
    if (series[3].points.empty()) series.pop_back();
    PlotAxes axes;
    axes.xLabel = "frame";
    axes.yLabel = "SNR (dB)";
    return svgLinePlot(series, axes);
}

// A figure for the CSV: empty when it does not exist.
std::string csvNumber(double v) {
    if (std::isnan(v)) return {};
    char text[32];
    std::snprintf(text, sizeof text, "%.3f", v);
    return text;
}

// The same for the page.
std::string htmlNumber(double v, int digits = 2) {
    if (std::isnan(v)) return "&ndash;";
    if (std::isinf(v)) return v > 0 ? "&infin;" : "&minus;&infin;";
    char text[32];
    std::snprintf(text, sizeof text, "%.*f", digits, v);
    return text;
}

std::string millions(uint64_t n) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", double(n) * 1e-6);
    return text;
}

const char* regionTitle(Region r) {
    switch (r) {
        case Region::All:
            return "whole frame";
        case Region::Predictable:
            return "predictable";
        default:
            return "not predictable";
    }
}

// Five labelled panels over the side-by-side strip (the labels share its width evenly, as
// the panels do up to their 2-pixel gaps).
void stripFigure(std::ostringstream& html, const std::vector<const char*>& labels,
                 const std::string& media, const std::string& caption,
                 const char* figureClass = "strip") {
    html << "<figure class=\"" << figureClass
         << "\"><div class=\"labels\" style=\"grid-template-columns:repeat(" << labels.size()
         << ",1fr)\">";
    for (const char* l : labels) html << "<span>" << l << "</span>";
    html << "</div>" << media << "<figcaption>" << caption << "</figcaption></figure>\n";
}

// The metrics table: a row per frame and region, the units in the headers.
void metricsTable(std::ostringstream& html, const std::vector<ReportFrame>& frames) {
    html << "<table>\n<thead><tr><th>frame</th><th class=\"name\">region</th><th>pixels</th>"
            "<th>SNR noisy (dB)</th><th>SNR denoised (dB)</th><th>SNR final (dB)</th>"
            "<th>SNR brute force, equal rays (dB)</th><th>PSNR final (dB)</th>"
            "<th>SNR final, reference noise removed (dB)</th><th>mcnr rays (millions)</th>"
            "<th>mcnr render time (s)</th><th>brute force spp (rays, millions)</th>"
            "</tr></thead>\n<tbody>\n";
    for (const ReportFrame& r : frames)
        for (const RegionFigures& g : r.regions) {
            html << "<tr><td>" << r.frame << "</td><td class=\"name\">" << regionTitle(g.region)
                 << "</td><td>" << g.pixels << "</td>";
            if (g.pixels == 0) {
                html << "<td colspan=\"6\" class=\"name\">no pixels</td>";
            } else {
                for (double v : {g.snrNoisy, g.snrDenoised, g.snrFinal})
                    html << "<td>" << htmlNumber(v) << "</td>";
                html << "<td>" << (r.bruteSpp > 0 ? htmlNumber(g.snrBrute) : "&ndash;") << "</td>";
                for (double v : {g.psnrFinal, g.snrFinalRefcorr})
                    html << "<td>" << htmlNumber(v) << "</td>";
            }
            html << "<td>" << millions(r.rays) << "</td><td>" << htmlNumber(r.seconds, 3)
                 << "</td><td>";
            if (r.bruteSpp > 0)
                html << r.bruteSpp << " (" << millions(r.bruteRays) << ")";
            else
                html << "&ndash;";
            html << "</td></tr>\n";
        }
    html << "</tbody></table>\n";
}

// The stage times, and the wall time when one process wrote the folder.
void stageTable(std::ostringstream& html, const Report& report) {
    html << "<h2>Stage times</h2>\n<table>\n<thead><tr><th class=\"name\">stage</th>"
            "<th>seconds</th><th class=\"name\">note</th></tr></thead>\n<tbody>\n";
    for (const ReportStage& st : report.stages)
        html << "<tr><td class=\"name\">" << xmlEscape(st.name) << "</td><td>"
             << htmlNumber(st.seconds, 1) << "</td><td class=\"name\">" << xmlEscape(st.note)
             << "</td></tr>\n";
    if (report.wallSeconds >= 0)
        html << "<tr><th class=\"name\">wall time</th><th>" << htmlNumber(report.wallSeconds, 1)
             << "</th><td class=\"name\">the stages (writing overlaps them), MP4 and "
                "report</td></tr>\n";
    html << "</tbody></table>\n";
}

// When denoising alone gains little over the whole frame, one sentence on why.
std::string denoisedGainNote(const std::vector<ReportFrame>& frames) {
    double denoisedGain = 0, finalGain = 0;
    int n = 0;
    for (const ReportFrame& r : frames)
        if (const RegionFigures* all = regionOf(r, Region::All); all && all->pixels) {
            denoisedGain += all->snrDenoised - all->snrNoisy;
            finalGain += all->snrFinal - all->snrNoisy;
            ++n;
        }
    if (n == 0 || !(denoisedGain < 0.5 * finalGain)) return {};
    char text[640];
    std::snprintf(text, sizeof text,
                  "<p class=\"note\">Denoised alone gains %.1f dB over the whole frame (final: "
                  "%.1f dB on average) because the fields that cannot be predicted from the "
                  "motion, such as highlights and reflections under a moving eye, are passed "
                  "through as rendered and left to the supersampling that makes the final "
                  "image.</p>\n",
                  denoisedGain / n, finalGain / n);
    return text;
}

// Sets data-media on <html> to "loaded" once every image and video has loaded, or to
// "failed: <files>": what a headless browser's test reads.
constexpr const char* kMediaCheck = R"(<script>
(function () {
  var media = Array.prototype.slice.call(document.querySelectorAll('img, video'));
  var left = media.length, failed = [];
  function settle(e, ok) {
    if (!ok) failed.push(e.getAttribute('src'));
    if (--left === 0)
      document.documentElement.dataset.media = failed.length ? 'failed: ' + failed.join(' ') : 'loaded';
  }
  if (left === 0) document.documentElement.dataset.media = 'loaded';
  media.forEach(function (e) {
    if (e.tagName === 'IMG') {
      if (e.complete) settle(e, e.naturalWidth > 0);
      else {
        e.addEventListener('load', function () { settle(e, e.naturalWidth > 0); });
        e.addEventListener('error', function () { settle(e, false); });
      }
    } else if (e.readyState >= 2) settle(e, e.videoWidth > 0);
    else {
      e.addEventListener('loadeddata', function () { settle(e, e.videoWidth > 0); });
      e.addEventListener('error', function () { settle(e, false); }, true);
    }
  });
})();
</script>
)";

// The full path of an executable found on PATH, or empty.
std::string findOnPath(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "");
    std::string d;
    while (std::getline(dirs, d, ':')) {
        if (d.empty()) continue;
        const std::filesystem::path candidate = std::filesystem::path(d) / program;
        if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
    return {};
}

// One argument for /bin/sh, single-quoted.
std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}
}  // namespace

std::string writeComparisonMp4(const std::string& dir, int first, int last, double fps,
                               std::string& why) {
    const std::string ffmpeg = findOnPath("ffmpeg");
    if (ffmpeg.empty()) {
        why = "ffmpeg is not installed";
        return {};
    }
    const std::filesystem::path d(dir);
    const std::string name = "noisy_vs_final.mp4";
    char rate[32];
    std::snprintf(rate, sizeof rate, "%g", fps);
    try {
        writeAtomically((d / name).string(), [&](const std::string& tmp) {
            std::string cmd = shellQuote(ffmpeg) + " -nostdin -y -loglevel error";
            for (const char* sub : {"noisy", "final"})
                cmd += std::string(" -framerate ") + rate + " -start_number " +
                       std::to_string(first) + " -i " +
                       shellQuote((d / sub / "frame_%04d.png").string());
            // H.264 in yuv420p needs even sizes: pad by a pixel where odd.
            cmd += " -frames:v " + std::to_string(last - first + 1) +
                   " -filter_complex '[0][1]hstack,pad=ceil(iw/2)*2:ceil(ih/2)*2,"
                   "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p'"
                   " -c:v libx264 -crf 18 -colorspace bt709 -color_primaries bt709"
                   " -color_trc bt709 -color_range tv -movflags +faststart -f mp4 " +
                   shellQuote(tmp);
            if (std::system(cmd.c_str()) != 0) throw std::runtime_error("ffmpeg failed: " + cmd);
        });
    } catch (const std::runtime_error& e) {
        why = e.what();
        return {};
    }
    return name;
}

std::string metricsCsv(const std::vector<ReportFrame>& frames) {
    std::string csv =
        "frame,region,snr_noisy_db,snr_denoised_db,snr_final_db,psnr_final_db,rays,seconds,"
        "snr_final_refcorr_db,pixels,brute_spp,brute_rays,snr_brute_db\n";
    for (const ReportFrame& r : frames)
        for (const RegionFigures& g : r.regions) {
            const bool empty = g.pixels == 0;
            auto figure = [&](double v) { return empty ? std::string() : csvNumber(v); };
            char time[32];
            std::snprintf(time, sizeof time, "%.3f", r.seconds);
            csv += std::to_string(r.frame) + "," + regionName(g.region) + "," + figure(g.snrNoisy) +
                   "," + figure(g.snrDenoised) + "," + figure(g.snrFinal) + "," +
                   figure(g.psnrFinal) + "," + std::to_string(r.rays) + "," + time + "," +
                   figure(g.snrFinalRefcorr) + "," + std::to_string(g.pixels) + ",";
            if (r.bruteSpp > 0)
                csv += std::to_string(r.bruteSpp) + "," + std::to_string(r.bruteRays) + "," +
                       figure(g.snrBrute);
            else
                csv += ",,";
            csv += "\n";
        }
    return csv;
}

void writeReport(const std::string& dir, const Report& report) {
    std::ostringstream html;
    html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            "<title>mcnr run: "
         << xmlEscape(report.scene)
         << "</title>\n<style>\n"
            "body{font-family:sans-serif;margin:1.5em auto;max-width:1600px;padding:0 1em;"
            "line-height:1.4}\n"
            "figure{margin:1em 0}figure img,figure video{width:100%;height:auto;display:block;"
            "image-rendering:pixelated}\n"
            ".labels{display:grid;font-weight:bold;text-align:center;padding-bottom:2px}\n"
            "figcaption{color:#555;font-size:90%}\n"
            "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;"
            "padding:2px 8px;text-align:right}th{background:#f2f2f2;vertical-align:bottom}"
            ".name{text-align:left;white-space:nowrap}\n.note{max-width:60em}\n"
            "figure.video{max-width:1000px}\n"
            ".wide{overflow-x:auto}\n</style>\n</head><body>\n<h1>mcnr run</h1>\n";
    for (const std::string& line : report.summary) html << "<p>" << xmlEscape(line) << "</p>\n";

    if (!report.stages.empty()) stageTable(html, report);

    if (!report.frames.empty()) {
        html << "<h2>Frames</h2>\n<p>Each strip: the noisy render, mcnr's final frame "
                "(denoised, then supersampled where prediction failed), the reference, the "
                "error |final &minus; reference| (white: the 99th percentile of the noisy "
                "frame's error) and the pixels that were supersampled (white).</p>\n";
        for (const ReportFrame& r : report.frames) {
            std::ostringstream img;
            img << "<img src=\"" << sideBySideName(r.frame) << "\" alt=\"frame " << r.frame
                << ": noisy, final, reference, error, supersampled\" width=\"" << 5 * r.width + 8
                << "\" height=\"" << r.height << "\">";
            stripFigure(html, {"noisy", "final", "reference", "error", "supersampled"}, img.str(),
                        "frame " + std::to_string(r.frame));
        }
    }
    if (!report.video.empty()) {
        html << "<h2>Video</h2>\n";
        stripFigure(
            html, {"noisy", "final"},
            "<video src=\"" + report.video + "\" controls loop muted preload=\"auto\"></video>",
            "every frame of the run: the noisy render beside mcnr's final frame", "video");
    }
    if (!report.frames.empty()) {
        html << "<h2>Metrics</h2>\n<p>SNR = 10 log<sub>10</sub>(&Sigma; R<sup>2</sup> / &Sigma; "
                "(X &minus; R)<sup>2</sup>) against the reference R. Predictable pixels had "
                "every field averaged over the whole window. Brute force at equal rays is a "
                "plain render of the frame at the spp that casts about as many rays as mcnr "
                "did (metrics.csv has the same figures).</p>\n"
             << denoisedGainNote(report.frames) << "<div class=\"wide\">";
        metricsTable(html, report.frames);
        html << "</div>\n<h2>SNR per reference frame (whole frame)</h2>\n"
             << svgPlot(report.frames);
    }
    html << kMediaCheck << "</body></html>\n";
    const std::string path = (std::filesystem::path(dir) / "report.html").string();
    writeTextFile(path, html.str());
}

}  // namespace mcnr
