// A small self-contained SVG line plot (no scripts, no external references): series of
// points with a legend, a linear or logarithmic x axis and a linear y axis. Used by the
// report's SNR-per-frame plot and by the bench's SNR curves.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace mcnr {

struct PlotSeries {
    std::string name;                               // in the legend
    std::string colour;                             // any SVG colour, e.g. "#c0392b"
    std::string dash;                               // stroke-dasharray, empty: solid
    std::vector<std::pair<double, double>> points;  // (x, y), drawn in order
};

enum class AxisScale { Linear, Log2, Log10 };

struct PlotAxes {
    std::string title, xLabel, yLabel;
    AxisScale x = AxisScale::Linear;
    std::vector<double> xTicks;  // empty: chosen from the data
    int width = 560, height = 260;
};

// Points with a non-positive x on a log axis, or non-finite values, are left out.
std::string svgLinePlot(const std::vector<PlotSeries>& series, const PlotAxes& axes);

// &, <, > and " as entities.
std::string xmlEscape(const std::string& text);

}  // namespace mcnr
