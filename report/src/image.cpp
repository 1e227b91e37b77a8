// Raster drawing and PNG output; see egm/image.hpp.
//
// Pixel coordinates: pixel (i, j) is column i, row j (row 0 at the top) and its
// centre is the point (i, j); drawing rounds coordinates to the nearest pixel.
#include "egm/image.hpp"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>

namespace egm::img {
namespace {

// ---------------------------------------------------------------------------
// Built-in font: 5x8 cells (rows 0-6 carry capitals and digits, row 7 the
// descenders), ASCII 32..126. One byte per row, bit 4 = leftmost column.
// Drawn for this project; no external font data.
constexpr int kGlyphW = 5;
constexpr int kGlyphRows = 8;
constexpr int kCapH = 7;     // height of capitals/digits
constexpr int kAdvance = 6;  // glyph width + 1 column spacing
constexpr int kLineH = 10;   // line pitch for '\n'

constexpr std::uint8_t kFont[95][kGlyphRows] = {
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // 32 ' '
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04, 0x00},  // 33 '!'
    {0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // 34 '"'
    {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A, 0x00},  // 35 '#'
    {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04, 0x00},  // 36 '$'
    {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03, 0x00},  // 37 '%'
    {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D, 0x00},  // 38 '&'
    {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00, 0x00},  // 39 '''
    {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02, 0x00},  // 40 '('
    {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08, 0x00},  // 41 ')'
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00, 0x00},  // 42 '*'
    {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00, 0x00},  // 43 '+'
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08},  // 44 ','
    {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00, 0x00},  // 45 '-'
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C, 0x00},  // 46 '.'
    {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00, 0x00},  // 47 '/'
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E, 0x00},  // 48 '0'
    {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E, 0x00},  // 49 '1'
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F, 0x00},  // 50 '2'
    {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E, 0x00},  // 51 '3'
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02, 0x00},  // 52 '4'
    {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E, 0x00},  // 53 '5'
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E, 0x00},  // 54 '6'
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08, 0x00},  // 55 '7'
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E, 0x00},  // 56 '8'
    {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C, 0x00},  // 57 '9'
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00, 0x00},  // 58 ':'
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08, 0x00},  // 59 ';'
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02, 0x00},  // 60 '<'
    {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00, 0x00},  // 61 '='
    {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08, 0x00},  // 62 '>'
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04, 0x00},  // 63 '?'
    {0x0E, 0x11, 0x01, 0x0D, 0x15, 0x15, 0x0E, 0x00},  // 64 '@'
    {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11, 0x00},  // 65 'A'
    {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E, 0x00},  // 66 'B'
    {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E, 0x00},  // 67 'C'
    {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C, 0x00},  // 68 'D'
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F, 0x00},  // 69 'E'
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10, 0x00},  // 70 'F'
    {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F, 0x00},  // 71 'G'
    {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11, 0x00},  // 72 'H'
    {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E, 0x00},  // 73 'I'
    {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C, 0x00},  // 74 'J'
    {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11, 0x00},  // 75 'K'
    {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F, 0x00},  // 76 'L'
    {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11, 0x00},  // 77 'M'
    {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11, 0x00},  // 78 'N'
    {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E, 0x00},  // 79 'O'
    {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10, 0x00},  // 80 'P'
    {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D, 0x00},  // 81 'Q'
    {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11, 0x00},  // 82 'R'
    {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E, 0x00},  // 83 'S'
    {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x00},  // 84 'T'
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E, 0x00},  // 85 'U'
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04, 0x00},  // 86 'V'
    {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A, 0x00},  // 87 'W'
    {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11, 0x00},  // 88 'X'
    {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04, 0x00},  // 89 'Y'
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F, 0x00},  // 90 'Z'
    {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E, 0x00},  // 91 '['
    {0x00, 0x10, 0x08, 0x04, 0x02, 0x01, 0x00, 0x00},  // 92 'backslash'
    {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E, 0x00},  // 93 ']'
    {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00, 0x00},  // 94 '^'
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F},  // 95 '_'
    {0x08, 0x04, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00},  // 96 '`'
    {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F, 0x00},  // 97 'a'
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E, 0x00},  // 98 'b'
    {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E, 0x00},  // 99 'c'
    {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F, 0x00},  // 100 'd'
    {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E, 0x00},  // 101 'e'
    {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08, 0x00},  // 102 'f'
    {0x00, 0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x0E},  // 103 'g'
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11, 0x00},  // 104 'h'
    {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E, 0x00},  // 105 'i'
    {0x02, 0x00, 0x06, 0x02, 0x02, 0x02, 0x12, 0x0C},  // 106 'j'
    {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12, 0x00},  // 107 'k'
    {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E, 0x00},  // 108 'l'
    {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11, 0x00},  // 109 'm'
    {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11, 0x00},  // 110 'n'
    {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E, 0x00},  // 111 'o'
    {0x00, 0x00, 0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10},  // 112 'p'
    {0x00, 0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x01},  // 113 'q'
    {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10, 0x00},  // 114 'r'
    {0x00, 0x00, 0x0F, 0x10, 0x0E, 0x01, 0x1E, 0x00},  // 115 's'
    {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06, 0x00},  // 116 't'
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D, 0x00},  // 117 'u'
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04, 0x00},  // 118 'v'
    {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A, 0x00},  // 119 'w'
    {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x00},  // 120 'x'
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0F, 0x01, 0x0E},  // 121 'y'
    {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F, 0x00},  // 122 'z'
    {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02, 0x00},  // 123 '{'
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04},  // 124 '|'
    {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08, 0x00},  // 125 '}'
    {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00, 0x00},  // 126 '~'
};

const std::uint8_t* glyph(char ch) {
  int c = static_cast<unsigned char>(ch);
  if (c < 32 || c > 126) c = '?';
  return kFont[c - 32];
}

int round_px(double v) {
  // Callers clip first, so v is within a few canvas sizes of 0.
  return static_cast<int>(std::floor(v + 0.5));
}

Rgb lerp(Rgb a, Rgb b, double t) {
  auto mix = [t](std::uint8_t u, std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(u + (static_cast<double>(v) - u) * t));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

template <std::size_t N>
Rgb from_table(const Rgb (&tab)[N], double t) {
  const double u = t * static_cast<double>(N - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(u), N - 2);
  return lerp(tab[i], tab[i + 1], u - static_cast<double>(i));
}

// Matplotlib's viridis sampled at 9 equally spaced points.
constexpr Rgb kViridis[] = {{68, 1, 84},    {71, 45, 123},  {59, 82, 139},
                            {44, 114, 142}, {33, 144, 140}, {39, 173, 129},
                            {93, 200, 99},  {170, 220, 50}, {253, 231, 37}};
// Moreland's cool-warm diverging map sampled at 9 equally spaced points.
constexpr Rgb kCoolwarm[] = {{59, 76, 192},   {98, 130, 234},  {141, 176, 254},
                             {184, 208, 249}, {221, 221, 221}, {245, 196, 173},
                             {244, 154, 123}, {222, 96, 77},   {180, 4, 38}};
// Matplotlib's tab10 qualitative palette.
constexpr Rgb kTab10[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                          {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127},
                          {188, 189, 34}, {23, 190, 207}};

bool same(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

// Liang-Barsky clip of a segment to [xmin, xmax] x [ymin, ymax]; false if outside.
bool clip_segment(double& x0, double& y0, double& x1, double& y1, double xmin, double ymin,
                  double xmax, double ymax) {
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  auto edge = [&](double p, double q) {
    if (p == 0) return q >= 0;
    const double r = q / p;
    if (p < 0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
    return true;
  };
  if (!edge(-dx, x0 - xmin) || !edge(dx, xmax - x0) || !edge(-dy, y0 - ymin) ||
      !edge(dy, ymax - y0))
    return false;
  const double ax = x0 + t0 * dx, ay = y0 + t0 * dy;
  x1 = x0 + t1 * dx;
  y1 = y0 + t1 * dy;
  x0 = ax;
  y0 = ay;
  return true;
}

// printf-style %.*g with a compact exponent ("1.5e-05" -> "1.5e-5", "2e+06" -> "2e6").
std::string fmt_g(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  std::string s = buf;
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mant = s.substr(0, e), ex = s.substr(e + 1);
  std::string sign;
  if (!ex.empty() && (ex[0] == '+' || ex[0] == '-')) {
    if (ex[0] == '-') sign = "-";
    ex.erase(0, 1);
  }
  while (ex.size() > 1 && ex[0] == '0') ex.erase(0, 1);
  return mant + "e" + sign + ex;
}

// Text rotated 90 degrees counter-clockwise (reads bottom to top); (px, py) is
// the bottom-left corner of the rotated text box.
void text_vertical(Canvas& cv, int px, int py, const std::string& s, Rgb c, int scale) {
  scale = std::max(1, scale);
  int oy = py;
  for (char ch : s) {
    const std::uint8_t* g = glyph(ch);
    for (int r = 0; r < kGlyphRows; ++r)
      for (int col = 0; col < kGlyphW; ++col)
        if ((g[r] >> (kGlyphW - 1 - col)) & 1)
          for (int a = 0; a < scale; ++a)
            for (int b = 0; b < scale; ++b)
              cv.set_px(px + r * scale + a, oy - col * scale - b, c);
    oy -= kAdvance * scale;
  }
}

// libpng error plumbing: the handler records the message and longjmps.
struct PngError {
  char msg[256] = "";
};
void png_error_fn(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  if (e) std::snprintf(e->msg, sizeof e->msg, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

// Only trivially destructible locals live here because of setjmp/longjmp.
bool png_write_rows(std::FILE* fp, int w, int h, png_bytep* rows, PngError* err) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, png_error_fn,
                                            png_warning_fn);
  if (!png) {
    std::snprintf(err->msg, sizeof err->msg, "cannot create libpng write struct");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(err->msg, sizeof err->msg, "cannot create libpng info struct");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // One filter for every row, "up": our pictures are flat colour fields and
  // lines, which it predicts as well as libpng's per-row choice among all
  // five (measured on the evaluation's maps: 5-10 % smaller files, in half
  // the time).
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------
Rgb colormap(double t, Colormap cm) {
  if (!(t >= 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  switch (cm) {
    case Colormap::Viridis: return from_table(kViridis, t);
    case Colormap::Coolwarm: return from_table(kCoolwarm, t);
    case Colormap::Gray: {
      const auto v = static_cast<std::uint8_t>(std::lround(255.0 * t));
      return {v, v, v};
    }
  }
  return from_table(kViridis, t);
}

int text_width_px(const std::string& s, int scale) {
  scale = std::max(1, scale);
  std::size_t longest = 0, cur = 0;
  for (char ch : s) {
    if (ch == '\n') {
      cur = 0;
      continue;
    }
    longest = std::max(longest, ++cur);
  }
  if (longest == 0) return 0;
  return (static_cast<int>(longest) * kAdvance - 1) * scale;
}

int text_height_px(int scale) { return kCapH * std::max(1, scale); }

// ---------------------------------------------------------------------------
Canvas::Canvas(int width_px, int height_px, Rgb background)
    : w_(std::max(1, width_px)), h_(std::max(1, height_px)),
      px_(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_), background) {
  // Default view: world = pixels, origin at the bottom-left pixel, y up.
  sx_ = 1;
  ox_ = 0;
  oy_ = h_ - 1;
  box_l_ = 0;
  box_t_ = 0;
  box_r_ = w_ - 1;
  box_b_ = h_ - 1;
}

void Canvas::set_view(double xmin, double xmax, double ymin, double ymax, int left_px,
                      int top_px, int right_px, int bottom_px) {
  if (left_px > right_px) std::swap(left_px, right_px);
  if (top_px > bottom_px) std::swap(top_px, bottom_px);
  if (xmin > xmax) std::swap(xmin, xmax);
  if (ymin > ymax) std::swap(ymin, ymax);
  // The box covers its pixels fully: edges half a pixel outside the centres.
  const double bw = right_px - left_px + 1.0, bh = bottom_px - top_px + 1.0;
  const double wx = xmax - xmin, wy = ymax - ymin;
  const bool okx = std::isfinite(wx) && wx > 0, oky = std::isfinite(wy) && wy > 0;
  double s = 1;
  if (okx && oky) s = std::min(bw / wx, bh / wy);
  else if (okx) s = bw / wx;
  else if (oky) s = bh / wy;
  const double cxw = std::isfinite(xmin + xmax) ? 0.5 * (xmin + xmax) : 0.0;
  const double cyw = std::isfinite(ymin + ymax) ? 0.5 * (ymin + ymax) : 0.0;
  sx_ = s;
  ox_ = 0.5 * (left_px + right_px) - s * cxw;
  oy_ = 0.5 * (top_px + bottom_px) + s * cyw;
  box_l_ = std::clamp(left_px, 0, w_ - 1);
  box_r_ = std::clamp(right_px, 0, w_ - 1);
  box_t_ = std::clamp(top_px, 0, h_ - 1);
  box_b_ = std::clamp(bottom_px, 0, h_ - 1);
}

std::array<double, 2> Canvas::to_px(double x, double y) const {
  return {ox_ + sx_ * x, oy_ - sx_ * y};
}

std::array<double, 2> Canvas::to_world(double px, double py) const {
  return {(px - ox_) / sx_, (oy_ - py) / sx_};
}

void Canvas::fill_by(const std::function<std::optional<Rgb>(double x, double y)>& f) {
  if (!f) return;
  fill_by_index([&](std::size_t, double x, double y) { return f(x, y); });
}

void Canvas::fill_by_index(const std::function<std::optional<Rgb>(std::size_t k, double x, double y)>& f) {
  if (!f) return;
  std::size_t k = 0;
  for (int j = box_t_; j <= box_b_; ++j)
    for (int i = box_l_; i <= box_r_; ++i, ++k) {
      const auto p = to_world(i, j);
      if (const auto c = f(k, p[0], p[1]))
        px_[static_cast<std::size_t>(j) * static_cast<std::size_t>(w_) + i] = *c;
    }
}

std::size_t Canvas::plot_box_pixels() const {
  return static_cast<std::size_t>(box_r_ - box_l_ + 1) * static_cast<std::size_t>(box_b_ - box_t_ + 1);
}

void Canvas::set_px(int px, int py, Rgb c) {
  if (px < 0 || py < 0 || px >= w_ || py >= h_) return;
  px_[static_cast<std::size_t>(py) * static_cast<std::size_t>(w_) + px] = c;
}

void Canvas::line_px(double x0, double y0, double x1, double y1, Rgb c, int thickness_px) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1))
    return;
  const int t = std::max(1, thickness_px);
  const double m = t + 1.0;
  if (!clip_segment(x0, y0, x1, y1, -m, -m, w_ - 1 + m, h_ - 1 + m)) return;
  // Round brush of diameter t (a full square for t <= 3).
  const int lo = -(t - 1) / 2, hi = lo + t - 1;
  const double cc = lo + (t - 1) / 2.0, r2 = t * t / 4.0 + 0.25;
  auto stamp = [&](int x, int y) {
    if (t == 1) return set_px(x, y, c);
    for (int dy = lo; dy <= hi; ++dy)
      for (int dx = lo; dx <= hi; ++dx)
        if ((dx - cc) * (dx - cc) + (dy - cc) * (dy - cc) <= r2) set_px(x + dx, y + dy, c);
  };
  // Bresenham between the rounded end points.
  int ix = round_px(x0), iy = round_px(y0);
  const int ex = round_px(x1), ey = round_px(y1);
  const int dx = std::abs(ex - ix), dy = -std::abs(ey - iy);
  const int stx = ix < ex ? 1 : -1, sty = iy < ey ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    stamp(ix, iy);
    if (ix == ex && iy == ey) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      ix += stx;
    }
    if (e2 <= dx) {
      err += dx;
      iy += sty;
    }
  }
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, int thickness_px) {
  const auto a = to_px(x0, y0), b = to_px(x1, y1);
  line_px(a[0], a[1], b[0], b[1], c, thickness_px);
}

void Canvas::polyline(const std::vector<Point>& pts, Rgb c, bool closed, int thickness_px) {
  if (pts.empty()) return;
  if (pts.size() == 1) {
    line(pts[0][0], pts[0][1], pts[0][0], pts[0][1], c, thickness_px);
    return;
  }
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    line(pts[i][0], pts[i][1], pts[i + 1][0], pts[i + 1][1], c, thickness_px);
  if (closed && pts.size() > 2)
    line(pts.back()[0], pts.back()[1], pts[0][0], pts[0][1], c, thickness_px);
}

void Canvas::circle(double cx, double cy, double r, Rgb c, int thickness_px) {
  if (!std::isfinite(r) || r < 0) return;
  const double r_px = r * sx_;
  const int n = std::clamp(static_cast<int>(2 * std::numbers::pi * r_px / 3.0), 24, 4096);
  std::vector<Point> pts(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    pts[static_cast<std::size_t>(k)] = {cx + r * std::cos(a), cy + r * std::sin(a)};
  }
  polyline(pts, c, true, thickness_px);
}

void Canvas::marker(double x, double y, Rgb c, int size_px) {
  const auto p = to_px(x, y);
  if (!std::isfinite(p[0]) || !std::isfinite(p[1])) return;
  if (std::abs(p[0]) > 1e7 || std::abs(p[1]) > 1e7) return;
  const int n = std::max(1, size_px);
  const int x0 = round_px(p[0]) - (n - 1) / 2, y0 = round_px(p[1]) - (n - 1) / 2;
  rect_px(x0, y0, x0 + n - 1, y0 + n - 1, c, true);
}

void Canvas::rect_px(int x0, int y0, int x1, int y1, Rgb c, bool filled) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  if (filled) {
    const int xa = std::max(x0, 0), xb = std::min(x1, w_ - 1);
    const int ya = std::max(y0, 0), yb = std::min(y1, h_ - 1);
    for (int j = ya; j <= yb; ++j)
      for (int i = xa; i <= xb; ++i) px_[static_cast<std::size_t>(j) * w_ + i] = c;
    return;
  }
  for (int i = std::max(x0, 0); i <= std::min(x1, w_ - 1); ++i) {
    set_px(i, y0, c);
    set_px(i, y1, c);
  }
  for (int j = std::max(y0, 0); j <= std::min(y1, h_ - 1); ++j) {
    set_px(x0, j, c);
    set_px(x1, j, c);
  }
}

void Canvas::text_px(int px, int py, const std::string& s, Rgb c, int scale) {
  scale = std::max(1, scale);
  int cx = px, cy = py;
  for (char ch : s) {
    if (ch == '\n') {
      cx = px;
      cy += kLineH * scale;
      continue;
    }
    const std::uint8_t* g = glyph(ch);
    for (int r = 0; r < kGlyphRows; ++r)
      for (int col = 0; col < kGlyphW; ++col)
        if ((g[r] >> (kGlyphW - 1 - col)) & 1)
          rect_px(cx + col * scale, cy + r * scale, cx + (col + 1) * scale - 1,
                  cy + (r + 1) * scale - 1, c, true);
    cx += kAdvance * scale;
  }
}

void Canvas::text(double x, double y, const std::string& s, Rgb c, int scale) {
  const auto p = to_px(x, y);
  if (!std::isfinite(p[0]) || !std::isfinite(p[1])) return;
  if (std::abs(p[0]) > 1e7 || std::abs(p[1]) > 1e7) return;
  text_px(round_px(p[0]), round_px(p[1]), s, c, scale);
}

void Canvas::colorbar_px(int x0, int y0, int x1, int y1, double vmin, double vmax,
                         const std::string& title, Colormap cm) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  const int s = std::max(1, (std::min(w_, h_) + 100) / 300);  // text scale, as in plots
  const int span = std::max(1, y1 - y0);
  for (int j = y0; j <= y1; ++j) {
    const Rgb c = colormap(static_cast<double>(y1 - j) / span, cm);  // max at the top
    for (int i = x0; i <= x1; ++i) set_px(i, j, c);
  }
  rect_px(x0, y0, x1, y1, kBlack, false);
  const double vals[3] = {vmax, 0.5 * (vmin + vmax), vmin};
  const int ys[3] = {y0, (y0 + y1) / 2, y1};
  for (int k = 0; k < 3; ++k) {
    line_px(x1 + 1, ys[k], x1 + 4 * s, ys[k], kBlack, 1);
    text_px(x1 + 6 * s, ys[k] - text_height_px(s) / 2, fmt_g(vals[k], 3), kBlack, s);
  }
  if (!title.empty()) {
    const int tw = text_width_px(title, s);
    int tx = (x0 + x1) / 2 - tw / 2;
    tx = std::clamp(tx, 0, std::max(0, w_ - tw));
    const int ty = std::max(0, y0 - 6 * s - text_height_px(s));
    text_px(tx, ty, title, kBlack, s);
  }
}

bool Canvas::write_png(const std::string& path, std::string* error) const {
  auto fail = [&](const std::string& msg) {
    if (error) *error = msg;
    return false;
  };
  std::vector<std::uint8_t> data(static_cast<std::size_t>(w_) * h_ * 3);
  for (std::size_t k = 0; k < px_.size(); ++k) {
    data[3 * k] = px_[k].r;
    data[3 * k + 1] = px_[k].g;
    data[3 * k + 2] = px_[k].b;
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(h_));
  for (int j = 0; j < h_; ++j) rows[j] = data.data() + static_cast<std::size_t>(j) * w_ * 3;

  std::FILE* fp = std::fopen(path.c_str(), "wb");
  if (!fp)
    return fail("cannot open '" + path + "' for writing: " + std::strerror(errno));
  PngError perr;
  const bool ok = png_write_rows(fp, w_, h_, rows.data(), &perr);
  const bool io_error = std::ferror(fp) != 0;
  const bool close_ok = std::fclose(fp) == 0;
  if (!ok || io_error || !close_ok) {
    std::remove(path.c_str());
    std::string why = perr.msg[0] ? perr.msg : "write error";
    return fail("cannot write PNG '" + path + "': " + why);
  }
  if (error) error->clear();
  return true;
}

// ---------------------------------------------------------------------------
// Line plots.
namespace {

struct Axis {
  double lo = 0, hi = 1;        // in plot coordinates (log10 of the value on log axes)
  std::vector<double> major;    // labelled ticks (plot coordinates)
  std::vector<std::string> labels;
  std::vector<double> minor;    // unlabelled ticks
};

// Nice linear axis with about `intervals` 1-2-5 steps covering [lo, hi].
Axis linear_axis(double lo, double hi, int intervals) {
  if (!(hi - lo > 1e-12 * std::max(std::abs(lo), std::abs(hi)))) {
    const double d = lo == 0 ? 1.0 : 0.1 * std::abs(lo);
    lo -= d;
    hi += d;
  }
  const double raw = (hi - lo) / std::max(1, intervals);
  int e = static_cast<int>(std::floor(std::log10(raw)));
  const double f = raw / std::pow(10.0, e);
  int m = f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10;
  if (m == 10) {
    m = 1;
    ++e;
  }
  const double step = m * std::pow(10.0, e);
  Axis a;
  const double klo = std::floor(lo / step + 1e-9), khi = std::ceil(hi / step - 1e-9);
  a.lo = klo * step;
  a.hi = khi * step;
  const double maxabs = std::max(std::abs(a.lo), std::abs(a.hi));
  const bool fixed = maxabs >= 1e-4 && maxabs < 1e6;
  const int decimals = std::max(0, -e);
  const int emax = maxabs > 0 ? static_cast<int>(std::floor(std::log10(maxabs))) : 0;
  const int sig = std::clamp(emax - e + 1, 1, 15);
  for (double k = klo; k <= khi + 0.5; k += 1) {
    double v = k * step;
    if (std::abs(v) < 1e-9 * step) v = 0;
    a.major.push_back(v);
    if (fixed) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
      a.labels.push_back(buf);
    } else {
      a.labels.push_back(v == 0 ? std::string("0") : fmt_g(v, sig));
    }
  }
  return a;
}

std::string decade_label(int k) {
  if (k >= -2 && k <= 3) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, -k), std::pow(10.0, k));
    return buf;
  }
  return "1e" + std::to_string(k);
}

// Log axis in decades; lo/hi are log10 values. Labels every `every` decades.
Axis log_axis(double lo, double hi, int every) {
  int dlo = static_cast<int>(std::floor(lo + 1e-9));
  int dhi = static_cast<int>(std::ceil(hi - 1e-9));
  if (dhi <= dlo) dhi = dlo + 1;
  Axis a;
  a.lo = dlo;
  a.hi = dhi;
  every = std::max(1, every);
  for (int k = dlo; k <= dhi; ++k) {
    if ((k - dlo) % every == 0) {
      a.major.push_back(k);
      a.labels.push_back(decade_label(k));
    } else {
      a.minor.push_back(k);
    }
    if (k < dhi && dhi - dlo <= 6)
      for (int mm = 2; mm <= 9; ++mm) a.minor.push_back(k + std::log10(mm));
  }
  return a;
}

// An axis whose labels fit into `length_px` pixels without overlapping.
// `extent` measures a label along the axis direction.
template <class Extent>
Axis fitted_axis(double lo, double hi, bool log, int length_px, Extent extent, int gap_px) {
  auto fits = [&](const Axis& a) {
    if (a.major.size() < 2) return true;
    int widest = 0;
    for (const auto& l : a.labels) widest = std::max(widest, extent(l));
    const double spacing = length_px * (a.major[1] - a.major[0]) / (a.hi - a.lo);
    return widest + gap_px <= spacing;
  };
  if (log) {
    const int ndec = std::max(1, static_cast<int>(std::ceil(hi - 1e-9) - std::floor(lo + 1e-9)));
    Axis a;
    for (int every = 1; every <= ndec; ++every) {
      a = log_axis(lo, hi, every);
      if (fits(a)) return a;
    }
    return a;
  }
  Axis a;
  for (int n = 6; n >= 1; --n) {
    a = linear_axis(lo, hi, n);
    if (fits(a)) return a;
  }
  return a;
}

}  // namespace

namespace {

// The data's range in plot coordinates (log10 on a log axis), over the points
// a log axis can show; (0, 1) where there are none.
struct PlotFrame {
  const PlotOptions& opts;
  bool usable(double x, double y) const {
    return std::isfinite(x) && std::isfinite(y) && (!opts.log_x || x > 0) && (!opts.log_y || y > 0);
  }
  double tx(double x) const { return opts.log_x ? std::log10(x) : x; }
  double ty(double y) const { return opts.log_y ? std::log10(y) : y; }
};

void data_range(const std::vector<Series>& series, const PlotFrame& f, double* xlo, double* xhi, double* ylo,
                double* yhi) {
  *xlo = std::numeric_limits<double>::infinity();
  *xhi = -*xlo;
  *ylo = *xlo;
  *yhi = -*xlo;
  for (const auto& se : series)
    for (std::size_t i = 0; i < se.x.size(); ++i)
      if (f.usable(se.x[i], se.y[i])) {
        *xlo = std::min(*xlo, f.tx(se.x[i]));
        *xhi = std::max(*xhi, f.tx(se.x[i]));
        *ylo = std::min(*ylo, f.ty(se.y[i]));
        *yhi = std::max(*yhi, f.ty(se.y[i]));
      }
  if (!(*xlo <= *xhi)) {
    *xlo = 0;
    *xhi = 1;
  }
  if (!(*ylo <= *yhi)) {
    *ylo = 0;
    *yhi = 1;
  }
}

// Where the plot box lies and how its axes are ticked: the y axis fitted on
// an estimated height, then the margins from its labels.
struct PlotLayout {
  int W, H, s, ts, ch;  // canvas, text scale, title scale, text height
  int L, R, T, B;       // the plot box (px)
  Axis xa, ya;
  double X(double v) const { return L + (v - xa.lo) / (xa.hi - xa.lo) * (R - L); }
  double Y(double v) const { return B - (v - ya.lo) / (ya.hi - ya.lo) * (B - T); }
};

PlotLayout layout(const PlotOptions& opts, double xlo, double xhi, double ylo, double yhi) {
  PlotLayout l;
  l.W = std::max(200, opts.width_px);
  l.H = std::max(150, opts.height_px);
  l.s = std::max(1, (std::min(l.W, l.H) + 100) / 300);
  l.ts = l.s + 1;
  l.ch = text_height_px(l.s);
  const int s = l.s, ch = l.ch;
  const int top = 10 * s + (opts.title.empty() ? 0 : text_height_px(l.ts) + 10 * s);
  const int bottom = 6 * s + ch + (opts.xlabel.empty() ? 0 : 8 * s + ch) + 10 * s;
  const int plot_h = l.H - top - bottom;
  l.ya = fitted_axis(ylo, yhi, opts.log_y, plot_h, [&](const std::string&) { return ch; }, 2 * ch);
  int ytick_w = 0;
  for (const auto& lab : l.ya.labels) ytick_w = std::max(ytick_w, text_width_px(lab, s));
  const int left = 8 * s + (opts.ylabel.empty() ? 0 : ch + 10 * s) + ytick_w + 8 * s;
  // The last x label is centred on the right edge; leave room for half of it.
  const int right = 24 * s;
  const int plot_w = l.W - left - right;
  l.xa = fitted_axis(xlo, xhi, opts.log_x, plot_w, [&](const std::string& lab) { return text_width_px(lab, s); }, 4 * ch);
  l.L = left;
  l.R = l.W - right;
  l.T = top;
  l.B = l.H - bottom;
  return l;
}

// Grid, ticks and their labels, the box, the title and the axis labels.
void draw_axes(Canvas& cv, const PlotLayout& l, const PlotOptions& opts) {
  const int s = l.s, ch = l.ch, L = l.L, R = l.R, T = l.T, B = l.B, W = l.W, H = l.H;
  const Rgb grid{225, 225, 225};
  for (double v : l.xa.major) cv.line_px(l.X(v), T, l.X(v), B, grid);
  for (double v : l.ya.major) cv.line_px(L, l.Y(v), R, l.Y(v), grid);
  for (std::size_t k = 0; k < l.xa.major.size(); ++k) {
    const double px = l.X(l.xa.major[k]);
    cv.line_px(px, B, px, B + 4 * s, kBlack, 1);
    const int w = text_width_px(l.xa.labels[k], s);
    cv.text_px(static_cast<int>(std::lround(px)) - w / 2, B + 7 * s, l.xa.labels[k], kBlack, s);
  }
  for (double v : l.xa.minor) cv.line_px(l.X(v), B, l.X(v), B + 2 * s, kBlack, 1);
  for (std::size_t k = 0; k < l.ya.major.size(); ++k) {
    const double py = l.Y(l.ya.major[k]);
    cv.line_px(L - 4 * s, py, L, py, kBlack, 1);
    const int w = text_width_px(l.ya.labels[k], s);
    cv.text_px(L - 7 * s - w, static_cast<int>(std::lround(py)) - ch / 2, l.ya.labels[k], kBlack, s);
  }
  for (double v : l.ya.minor) cv.line_px(L - 2 * s, l.Y(v), L, l.Y(v), kBlack, 1);
  cv.rect_px(L, T, R, B, kBlack, false);
  if (!opts.title.empty()) {
    const int w = text_width_px(opts.title, l.ts);
    const int x = std::clamp((L + R) / 2 - w / 2, 0, std::max(0, W - w));
    cv.text_px(x, 10 * s, opts.title, kBlack, l.ts);
  }
  if (!opts.xlabel.empty()) {
    const int w = text_width_px(opts.xlabel, s);
    const int x = std::clamp((L + R) / 2 - w / 2, 0, std::max(0, W - w));
    cv.text_px(x, B + 7 * s + ch + 8 * s, opts.xlabel, kBlack, s);
  }
  if (!opts.ylabel.empty()) {
    const int len = text_width_px(opts.ylabel, s);
    const int y = std::clamp((T + B) / 2 + len / 2, std::min(len, H - 1), H - 1);
    text_vertical(cv, 8 * s, y, opts.ylabel, kBlack, s);
  }
}

// Series sharing the default colour get distinct tab10 colours, skipping
// palette entries other series use explicitly.
std::vector<Rgb> series_colors(const std::vector<Series>& series) {
  const Rgb def = Series{}.color;
  std::vector<Rgb> colors;
  std::size_t n_default = 0;
  for (const auto& se : series) n_default += same(se.color, def) ? 1 : 0;
  std::vector<Rgb> palette;
  for (const Rgb& c : kTab10) {
    bool taken = false;
    for (const auto& se : series) taken = taken || (!same(se.color, def) && same(se.color, c));
    if (!taken) palette.push_back(c);
  }
  std::size_t k = 0;
  for (const auto& se : series) {
    if (n_default > 1 && same(se.color, def)) colors.push_back(palette[k++ % palette.size()]);
    else colors.push_back(se.color);
  }
  return colors;
}

// The series' lines and markers; returns the pixels drawn (for the legend).
std::vector<std::array<double, 2>> draw_series(Canvas& cv, const PlotLayout& l, const PlotFrame& f,
                                               const std::vector<Series>& series, const std::vector<Rgb>& colors) {
  const int lw = l.s, msize = 2 * l.s + 3;
  std::vector<std::array<double, 2>> drawn;
  for (std::size_t si = 0; si < series.size(); ++si) {
    const auto& se = series[si];
    bool have_prev = false;
    double px0 = 0, py0 = 0;
    for (std::size_t i = 0; i < se.x.size(); ++i) {
      if (!f.usable(se.x[i], se.y[i])) {
        have_prev = false;
        continue;
      }
      const double px = l.X(f.tx(se.x[i])), py = l.Y(f.ty(se.y[i]));
      drawn.push_back({px, py});
      if (have_prev && se.lines) cv.line_px(px0, py0, px, py, colors[si], lw);
      else if (se.lines || !se.markers) cv.line_px(px, py, px, py, colors[si], lw);
      px0 = px;
      py0 = py;
      have_prev = true;
    }
    if (se.markers)
      for (std::size_t i = 0; i < se.x.size(); ++i)
        if (f.usable(se.x[i], se.y[i])) {
          const int mx = static_cast<int>(std::lround(l.X(f.tx(se.x[i])))) - (msize - 1) / 2;
          const int my = static_cast<int>(std::lround(l.Y(f.ty(se.y[i])))) - (msize - 1) / 2;
          cv.rect_px(mx, my, mx + msize - 1, my + msize - 1, colors[si], true);
        }
  }
  return drawn;
}

// The legend, in the plot corner covering the fewest data points.
void draw_legend(Canvas& cv, const PlotLayout& l, const std::vector<Series>& series, const std::vector<Rgb>& colors,
                 const std::vector<std::array<double, 2>>& drawn) {
  std::vector<std::size_t> entries;
  for (std::size_t si = 0; si < series.size(); ++si)
    if (!series[si].label.empty()) entries.push_back(si);
  if (entries.empty()) return;
  const int s = l.s, ch = l.ch, lw = s, msize = 2 * s + 3;
  const int sample = 20 * s, pad = 6 * s, row = ch + 6 * s;
  int label_w = 0;
  for (auto si : entries) label_w = std::max(label_w, text_width_px(series[si].label, s));
  const int bw = pad + sample + pad + label_w + pad;
  const int bh = pad + static_cast<int>(entries.size()) * row;
  const int inset = 8 * s;
  const int cand[4][2] = {{l.R - inset - bw, l.T + inset},
                          {l.L + inset, l.T + inset},
                          {l.R - inset - bw, l.B - inset - bh},
                          {l.L + inset, l.B - inset - bh}};
  int best = 0;
  std::size_t best_count = std::numeric_limits<std::size_t>::max();
  for (int c = 0; c < 4; ++c) {
    std::size_t count = 0;
    for (const auto& p : drawn)
      if (p[0] >= cand[c][0] - pad && p[0] <= cand[c][0] + bw + pad && p[1] >= cand[c][1] - pad &&
          p[1] <= cand[c][1] + bh + pad)
        ++count;
    if (count < best_count) {
      best_count = count;
      best = c;
    }
  }
  const int lx = cand[best][0], ly = cand[best][1];
  cv.rect_px(lx, ly, lx + bw, ly + bh, kWhite, true);
  cv.rect_px(lx, ly, lx + bw, ly + bh, Rgb{120, 120, 120}, false);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const auto si = entries[k];
    const int yc = ly + pad + static_cast<int>(k) * row + ch / 2;
    cv.line_px(lx + pad, yc, lx + pad + sample, yc, colors[si], lw);
    if (series[si].markers) {
      const int mx = lx + pad + sample / 2 - (msize - 1) / 2;
      cv.rect_px(mx, yc - (msize - 1) / 2, mx + msize - 1, yc - (msize - 1) / 2 + msize - 1, colors[si], true);
    }
    cv.text_px(lx + pad + sample + pad, yc - ch / 2, series[si].label, kBlack, s);
  }
}

}  // namespace

bool write_line_plot(const std::string& path, const std::vector<Series>& series, const PlotOptions& opts,
                     std::string* error) {
  for (const auto& s : series)
    if (s.x.size() != s.y.size()) {
      if (error)
        *error = "cannot plot '" + path + "': series '" + s.label + "' has " + std::to_string(s.x.size()) +
                 " x values but " + std::to_string(s.y.size()) + " y values";
      return false;
    }
  const PlotFrame frame{opts};
  double xlo, xhi, ylo, yhi;
  data_range(series, frame, &xlo, &xhi, &ylo, &yhi);
  const PlotLayout l = layout(opts, xlo, xhi, ylo, yhi);
  Canvas cv(l.W, l.H);
  draw_axes(cv, l, opts);
  const std::vector<Rgb> colors = series_colors(series);
  const auto drawn = draw_series(cv, l, frame, series, colors);
  draw_legend(cv, l, series, colors, drawn);
  return cv.write_png(path, error);
}

}  // namespace egm::img
