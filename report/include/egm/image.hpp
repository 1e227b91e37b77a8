#pragma once
// Minimal raster drawing and PNG output (libpng) for pictures a person looks
// at: field maps, geometry views, x-y plots. No sub-model uses this; io code does.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace egm::img {

struct Rgb { std::uint8_t r = 0, g = 0, b = 0; };
inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};

enum class Colormap { Viridis, Coolwarm, Gray };
// t in [0,1] (clamped) -> colour.
Rgb colormap(double t, Colormap cm = Colormap::Viridis);

using Point = std::array<double, 2>;

// Size in pixels of text drawn by Canvas::text_px (one line; '\n' not measured).
int text_width_px(const std::string& s, int scale = 1);
int text_height_px(int scale = 1);  // cap height of the font (no descender)

// A picture in pixels with a world (x, y) view mapped into a plot box.
class Canvas {
 public:
  Canvas(int width_px, int height_px, Rgb background = kWhite);
  int width() const { return w_; }
  int height() const { return h_; }

  // Map the world box into the pixel box [left, right] x [top, bottom] of the
  // canvas, same scale on both axes (aspect kept, box centred); y up.
  void set_view(double xmin, double xmax, double ymin, double ymax,
                int left_px, int top_px, int right_px, int bottom_px);
  std::array<double, 2> to_px(double x, double y) const;
  std::array<double, 2> to_world(double px, double py) const;

  // Colour every pixel of the plot box whose world centre gets a colour.
  void fill_by(const std::function<std::optional<Rgb>(double x, double y)>& f);
  // The same with the pixel's index in the plot box too (row by row from its
  // top-left, 0 ... plot_box_pixels() - 1): for callers that compute what lies
  // under each pixel once and draw several pictures of it.
  void fill_by_index(const std::function<std::optional<Rgb>(std::size_t k, double x, double y)>& f);
  std::size_t plot_box_pixels() const;
  void line(double x0, double y0, double x1, double y1, Rgb c, int thickness_px = 1);
  void polyline(const std::vector<Point>& pts, Rgb c, bool closed, int thickness_px = 1);
  void circle(double cx, double cy, double r, Rgb c, int thickness_px = 1);
  void marker(double x, double y, Rgb c, int size_px = 5);  // filled square
  // Text with a built-in bitmap font (ASCII 32-126); position in pixels (top-left).
  void text_px(int px, int py, const std::string& s, Rgb c, int scale = 1);
  void text(double x, double y, const std::string& s, Rgb c, int scale = 1);  // world position
  // Pixel-space primitives.
  void set_px(int px, int py, Rgb c);
  void line_px(double x0, double y0, double x1, double y1, Rgb c, int thickness_px = 1);
  void rect_px(int x0, int y0, int x1, int y1, Rgb c, bool filled);
  // Vertical colour bar with min/max/mid labels and a title, at pixel box.
  void colorbar_px(int x0, int y0, int x1, int y1, double vmin, double vmax,
                   const std::string& title, Colormap cm = Colormap::Viridis);

  // Write the image; false and *error set on failure.
  bool write_png(const std::string& path, std::string* error) const;

 private:
  int w_, h_;
  std::vector<Rgb> px_;
  double sx_ = 1, ox_ = 0, oy_ = 0;  // world->pixel: px = ox + sx x, py = oy - sx y
  int box_l_ = 0, box_t_ = 0, box_r_ = 0, box_b_ = 0;  // plot box (inclusive pixels)
};

// An x-y line plot with axes, ticks, labels and a legend.
struct Series {
  std::string label;
  std::vector<double> x, y;
  Rgb color{31, 119, 180};
  bool markers = true;
  bool lines = true;   // false: a scatter of markers
};
struct PlotOptions {
  std::string title, xlabel, ylabel;
  bool log_x = false, log_y = false;
  int width_px = 900, height_px = 600;
};
bool write_line_plot(const std::string& path, const std::vector<Series>& series,
                     const PlotOptions& opts, std::string* error);

}  // namespace egm::img
