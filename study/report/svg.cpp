#include "study/report/svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace drcmpc::svg {
namespace {

std::string n(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  // 12.50 -> 12.5, 12.00 -> 12: smaller files, same picture.
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string attrs(const Style& s) {
  std::string a = " stroke=\"" + s.stroke + "\" fill=\"" + s.fill + "\"";
  if (s.stroke != "none") a += " stroke-width=\"" + n(s.width) + "\"";
  if (!s.dash.empty()) a += " stroke-dasharray=\"" + s.dash + "\"";
  if (s.opacity < 1.0) a += " opacity=\"" + n(s.opacity) + "\"";
  return a;
}

}  // namespace

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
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
  }
  return out;
}

Canvas::Canvas(double width, double height) : w_(width), h_(height) {}

void Canvas::line(double x1, double y1, double x2, double y2, const Style& s) {
  body_ += "<line x1=\"" + n(x1) + "\" y1=\"" + n(y1) + "\" x2=\"" + n(x2) + "\" y2=\"" + n(y2) +
           "\"" + attrs(s) + "/>\n";
}

void Canvas::polyline(const std::vector<std::pair<double, double>>& points, const Style& s) {
  if (points.empty()) return;
  std::string p;
  // Appended piece by piece: GCC 12's -Wrestrict misfires on "x" + std::string (bug 105329).
  for (const auto& [x, y] : points) {
    if (!p.empty()) p += ' ';
    p += n(x);
    p += ',';
    p += n(y);
  }
  body_ += "<polyline points=\"" + p + "\"" + attrs(s) + "/>\n";
}

void Canvas::rect(double x, double y, double w, double h, const Style& s) {
  body_ += "<rect x=\"" + n(x) + "\" y=\"" + n(y) + "\" width=\"" + n(std::max(0.0, w)) +
           "\" height=\"" + n(std::max(0.0, h)) + "\"" + attrs(s) + "/>\n";
}

void Canvas::circle(double cx, double cy, double r, const Style& s) {
  body_ +=
      "<circle cx=\"" + n(cx) + "\" cy=\"" + n(cy) + "\" r=\"" + n(r) + "\"" + attrs(s) + "/>\n";
}

void Canvas::ellipse(double cx, double cy, double rx, double ry, const Style& s) {
  body_ += "<ellipse cx=\"" + n(cx) + "\" cy=\"" + n(cy) + "\" rx=\"" + n(rx) + "\" ry=\"" + n(ry) +
           "\"" + attrs(s) + "/>\n";
}

void Canvas::text(double x, double y, const std::string& text, const TextStyle& t) {
  std::string a = " x=\"" + n(x) + "\" y=\"" + n(y) + "\" font-size=\"" + n(t.size) +
                  "\" text-anchor=\"" + t.anchor + "\" fill=\"" + t.color + "\"";
  if (t.bold) a += " font-weight=\"bold\"";
  if (t.rotate != 0.0) a += " transform=\"rotate(" + n(t.rotate) + " " + n(x) + " " + n(y) + ")\"";
  body_ += "<text" + a + ">" + escape(text) + "</text>\n";
}

void Canvas::title(const std::string& text) {
  // Wrap the last element: <x .../> becomes <x ...><title>..</title></x>.
  const size_t end = body_.rfind("/>\n");
  if (end == std::string::npos || end + 3 != body_.size()) return;
  const size_t start = body_.rfind('<', end);
  const size_t space = body_.find(' ', start);
  const std::string tag = body_.substr(start + 1, space - start - 1);
  body_ = body_.substr(0, end) + "><title>" + escape(text) + "</title></" + tag + ">\n";
}

std::string Canvas::str(bool standalone) const {
  std::string head = standalone ? "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" : "";
  head += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + n(w_) + "\" height=\"" + n(h_) +
          "\" viewBox=\"0 0 " + n(w_) + " " + n(h_) +
          "\" font-family=\"Helvetica, Arial, sans-serif\">\n";
  return head + "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n" + body_ + "</svg>\n";
}

double Scale::operator()(double v) const {
  double a = d0, b = d1, x = v;
  if (log) {
    a = std::log10(std::max(a, 1e-300));
    b = std::log10(std::max(b, 1e-300));
    x = std::log10(std::max(x, 1e-300));
  }
  if (b == a) return 0.5 * (p0 + p1);
  return p0 + (x - a) / (b - a) * (p1 - p0);
}

std::vector<double> ticks(double lo, double hi, int count, bool log) {
  std::vector<double> out;
  if (!(hi > lo)) return {lo};
  if (log) {
    const int e0 = static_cast<int>(std::floor(std::log10(lo)));
    const int e1 = static_cast<int>(std::ceil(std::log10(hi)));
    const bool fine = e1 - e0 <= 2;
    for (int e = e0; e <= e1; ++e)
      for (double m : fine ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
        const double v = m * std::pow(10.0, e);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push_back(v);
      }
    return out;
  }
  const double raw = (hi - lo) / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    out.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return out;
}

std::string tickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

const std::string& palette(size_t k) {
  static const std::vector<std::string> colours = {"#0072B2", "#E69F00", "#009E73",
                                                   "#CC79A7", "#56B4E9", "#D55E00",
                                                   "#F0E442", "#000000", "#999999"};
  return colours[k % colours.size()];
}

}  // namespace drcmpc::svg
