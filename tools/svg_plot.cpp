#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mcnr {

std::string xmlEscape(const std::string& text) {
    std::string out;
    for (char c : text) switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    return out;
}

namespace {

double scaled(double x, AxisScale s) {
    return s == AxisScale::Log2 ? std::log2(x) : s == AxisScale::Log10 ? std::log10(x) : x;
}

bool usable(double x, double y, AxisScale s) {
    return std::isfinite(x) && std::isfinite(y) && (s == AxisScale::Linear || x > 0);
}

// Powers of two, or 1-2-5 steps per decade, or the data's own x values.
std::vector<double> autoTicks(double lo, double hi, AxisScale s,
                              const std::vector<PlotSeries>& series) {
    std::vector<double> ticks;
    if (s == AxisScale::Log2) {
        for (double t = std::exp2(std::floor(std::log2(lo))); t <= hi * 1.0001; t *= 2)
            if (t >= lo * 0.9999) ticks.push_back(t);
    } else if (s == AxisScale::Log10) {
        for (double d = std::pow(10.0, std::floor(std::log10(lo))); d <= hi; d *= 10)
            for (double m : {1.0, 2.0, 5.0})
                if (m * d >= lo * 0.9999 && m * d <= hi * 1.0001) ticks.push_back(m * d);
    } else {
        for (const PlotSeries& p : series)
            for (const auto& [x, y] : p.points) ticks.push_back(x);
        std::sort(ticks.begin(), ticks.end());
        ticks.erase(std::unique(ticks.begin(), ticks.end()), ticks.end());
    }
    return ticks;
}

}  // namespace

std::string svgLinePlot(const std::vector<PlotSeries>& series, const PlotAxes& axes) {
    size_t longest = 0;
    for (const PlotSeries& p : series) longest = std::max(longest, p.name.size());
    const int W = axes.width, H = axes.height, left = 55, bottom = 38;
    const int right = std::max(110, 40 + 7 * int(longest));  // the legend's width
    const int top = axes.title.empty() ? 15 : 30;
    double x0 = 1e300, x1 = -1e300, lo = 1e300, hi = -1e300;
    for (const PlotSeries& p : series)
        for (const auto& [x, y] : p.points)
            if (usable(x, y, axes.x)) {
                x0 = std::min(x0, x), x1 = std::max(x1, x);
                lo = std::min(lo, y), hi = std::max(hi, y);
            }
    if (x0 > x1) x0 = 1, x1 = 2, lo = 0, hi = 1;  // nothing to draw
    lo = std::floor(lo - 1.0);
    hi = std::ceil(hi + 1.0);
    double sx0 = scaled(x0, axes.x), sx1 = scaled(x1, axes.x);
    if (sx1 <= sx0) sx1 = sx0 + 1;
    auto X = [&](double x) {
        return left + (W - left - right) * (scaled(x, axes.x) - sx0) / (sx1 - sx0);
    };
    auto Y = [&](double v) { return top + (H - top - bottom) * (hi - v) / (hi - lo); };
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" font-family=\"sans-serif\">\n";
    s << "<rect x=\"0\" y=\"0\" width=\"" << W << "\" height=\"" << H << "\" fill=\"white\"/>\n";
    if (!axes.title.empty())
        s << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\">" << xmlEscape(axes.title)
          << "</text>\n";
    s << "<line x1=\"" << left << "\" y1=\"" << H - bottom << "\" x2=\"" << W - right << "\" y2=\""
      << H - bottom << "\" stroke=\"black\"/>\n<line x1=\"" << left << "\" y1=\"" << top
      << "\" x2=\"" << left << "\" y2=\"" << H - bottom << "\" stroke=\"black\"/>\n";
    // y: the ends and whole steps between them.
    const double step = std::max(1.0, std::ceil((hi - lo) / 6.0));
    for (double v = lo; v <= hi + 1e-9; v += step)
        s << "<text x=\"" << left - 4 << "\" y=\"" << Y(v) + 4
          << "\" font-size=\"11\" text-anchor=\"end\">" << v << "</text>\n<line x1=\"" << left
          << "\" y1=\"" << Y(v) << "\" x2=\"" << W - right << "\" y2=\"" << Y(v)
          << "\" stroke=\"#eee\"/>\n";
    for (double t : axes.xTicks.empty() ? autoTicks(x0, x1, axes.x, series) : axes.xTicks)
        if (usable(t, 0, axes.x))
            s << "<text x=\"" << X(t) << "\" y=\"" << H - bottom + 14
              << "\" font-size=\"11\" text-anchor=\"middle\">" << t << "</text>\n";
    s << "<text x=\"" << (left + W - right) / 2 << "\" y=\"" << H - 6
      << "\" font-size=\"11\" text-anchor=\"middle\">" << xmlEscape(axes.xLabel) << "</text>\n";
    s << "<text x=\"12\" y=\"" << (top + H - bottom) / 2 << "\" font-size=\"11\" "
      << "text-anchor=\"middle\" transform=\"rotate(-90 12 " << (top + H - bottom) / 2 << ")\">"
      << xmlEscape(axes.yLabel) << "</text>\n";
    for (size_t k = 0; k < series.size(); ++k) {
        const PlotSeries& p = series[k];
        const std::string dash =
            p.dash.empty() ? "" : " stroke-dasharray=\"" + xmlEscape(p.dash) + "\"";
        s << "<polyline fill=\"none\" stroke=\"" << xmlEscape(p.colour) << "\" stroke-width=\"2\""
          << dash << " points=\"";
        for (const auto& [x, y] : p.points)
            if (usable(x, y, axes.x)) s << X(x) << "," << Y(y) << " ";
        s << "\"/>\n";
        for (const auto& [x, y] : p.points)
            if (usable(x, y, axes.x))
                s << "<circle cx=\"" << X(x) << "\" cy=\"" << Y(y) << "\" r=\"3\" fill=\""
                  << xmlEscape(p.colour) << "\"/>\n";
        const int ly = top + 10 + 16 * int(k), lx = W - right + 10;
        s << "<line x1=\"" << lx << "\" y1=\"" << ly - 4 << "\" x2=\"" << lx + 20 << "\" y2=\""
          << ly - 4 << "\" stroke=\"" << xmlEscape(p.colour) << "\" stroke-width=\"2\"" << dash
          << "/>\n<text x=\"" << lx + 25 << "\" y=\"" << ly << "\" font-size=\"12\" fill=\""
          << xmlEscape(p.colour) << "\">" << xmlEscape(p.name) << "</text>\n";
    }
    s << "</svg>\n";
    return s.str();
}

}  // namespace mcnr
