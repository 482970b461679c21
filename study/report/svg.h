#pragma once
// A minimal SVG writer for the report's figures: the project draws its own plots, so that a
// report needs no plotting tool at run time. Coordinates are SVG user units (pixels), y down.
#include <string>
#include <utility>
#include <vector>

namespace drcmpc::svg {

struct Style {
  Style(std::string stroke_ = "none", std::string fill_ = "none", double width_ = 1.0,
        std::string dash_ = "", double opacity_ = 1.0)
      : stroke(std::move(stroke_)),
        fill(std::move(fill_)),
        width(width_),
        dash(std::move(dash_)),
        opacity(opacity_) {}
  std::string stroke;
  std::string fill;
  double width;
  std::string dash;  // stroke-dasharray, e.g. "4 3"
  double opacity;
};

struct TextStyle {
  TextStyle(double size_ = 12.0, std::string anchor_ = "start", std::string color_ = "#222",
            double rotate_ = 0.0, bool bold_ = false)
      : size(size_),
        anchor(std::move(anchor_)),
        color(std::move(color_)),
        rotate(rotate_),
        bold(bold_) {}
  double size;
  std::string anchor;  // start | middle | end
  std::string color;
  double rotate;  // degrees, about the anchor point
  bool bold;
};

std::string escape(const std::string& text);

class Canvas {
 public:
  Canvas(double width, double height);
  double width() const { return w_; }
  double height() const { return h_; }

  void line(double x1, double y1, double x2, double y2, const Style& s);
  void polyline(const std::vector<std::pair<double, double>>& points, const Style& s);
  void rect(double x, double y, double w, double h, const Style& s);
  void circle(double cx, double cy, double r, const Style& s);
  void ellipse(double cx, double cy, double rx, double ry, const Style& s);
  void text(double x, double y, const std::string& text, const TextStyle& t);
  // A tooltip for the element drawn last (shown by browsers on hover).
  void title(const std::string& text);

  // standalone: with the XML declaration, for a file of its own; otherwise for inline HTML.
  std::string str(bool standalone) const;

 private:
  double w_, h_;
  std::string body_;
};

// A linear or log10 map from data to pixels.
struct Scale {
  double d0 = 0.0, d1 = 1.0;  // data range
  double p0 = 0.0, p1 = 1.0;  // pixel range
  bool log = false;
  double operator()(double v) const;
};

// About n "nice" tick values (1, 2, 5 x 10^k steps) covering [lo, hi]; log scales get the
// decades (and 2, 5 between them when there are few).
std::vector<double> ticks(double lo, double hi, int n, bool log);
std::string tickLabel(double v);

// The categorical colours of the figures (colour-blind safe, Okabe-Ito order).
const std::string& palette(size_t k);

}  // namespace drcmpc::svg
