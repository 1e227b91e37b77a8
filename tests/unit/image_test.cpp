// Picture output (egm/image.hpp): PNG round trip through libpng, drawing
// primitives, colour maps and line plots.
#include "egm/image.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace egm::img;

namespace {

struct Decoded {
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgb;
  Rgb at(int x, int y) const {
    const std::size_t k = 3 * (static_cast<std::size_t>(y) * w + x);
    return {rgb[k], rgb[k + 1], rgb[k + 2]};
  }
};

// Read a PNG with libpng's simplified API, as 8-bit RGB.
bool read_png(const std::string& path, Decoded* out) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return false;
  image.format = PNG_FORMAT_RGB;
  out->w = static_cast<int>(image.width);
  out->h = static_cast<int>(image.height);
  out->rgb.assign(PNG_IMAGE_SIZE(image), 0);
  const bool ok = png_image_finish_read(&image, nullptr, out->rgb.data(), 0, nullptr) != 0;
  png_image_free(&image);
  return ok;
}

bool eq(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

class ImageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("egm_image_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

constexpr Rgb kRed{255, 0, 0};
constexpr Rgb kBlue{0, 0, 255};

}  // namespace

TEST_F(ImageTest, PngRoundTripSizeAndPixels) {
  Canvas cv(64, 48, kWhite);
  cv.set_px(3, 5, kRed);
  cv.set_px(63, 47, kBlue);
  cv.set_px(-1, 0, kRed);   // outside: ignored
  cv.set_px(64, 0, kRed);
  std::string err;
  ASSERT_TRUE(cv.write_png(file("a.png"), &err)) << err;
  Decoded d;
  ASSERT_TRUE(read_png(file("a.png"), &d));
  EXPECT_EQ(d.w, 64);
  EXPECT_EQ(d.h, 48);
  EXPECT_TRUE(eq(d.at(3, 5), kRed));
  EXPECT_TRUE(eq(d.at(63, 47), kBlue));
  EXPECT_TRUE(eq(d.at(0, 0), kWhite));
  EXPECT_TRUE(eq(d.at(4, 5), kWhite));
}

TEST_F(ImageTest, WritePngToMissingDirectoryFailsNamingThePath) {
  Canvas cv(8, 8);
  const std::string path = file("no_such_dir/sub/x.png");
  std::string err;
  EXPECT_FALSE(cv.write_png(path, &err));
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(cv.write_png(path, nullptr));  // null error pointer is allowed
}

TEST_F(ImageTest, ViewMapsWorldBoxWithEqualScaleAndYUp) {
  Canvas cv(200, 100);
  // World 2 x 1 into a 100 x 100 box: scale 50 px per unit, centred vertically.
  cv.set_view(0, 2, 0, 1, 0, 0, 99, 99);
  const auto lo = cv.to_px(0, 0), hi = cv.to_px(2, 1);
  EXPECT_NEAR(hi[0] - lo[0], 100.0, 1e-9);
  EXPECT_NEAR(lo[1] - hi[1], 50.0, 1e-9);  // y up: larger y -> smaller row
  EXPECT_NEAR(0.5 * (lo[1] + hi[1]), 49.5, 1e-9);
  const auto w = cv.to_world(37.0, 12.0);
  const auto back = cv.to_px(w[0], w[1]);
  EXPECT_NEAR(back[0], 37.0, 1e-9);
  EXPECT_NEAR(back[1], 12.0, 1e-9);
}

TEST_F(ImageTest, FillByColoursTheKnownRegionOnly) {
  Canvas cv(100, 100, kWhite);
  cv.set_view(-1, 1, -1, 1, 10, 10, 89, 89);  // 80 px for 2 units
  cv.fill_by([](double x, double y) -> std::optional<Rgb> {
    if (x * x + y * y <= 0.25) return kRed;  // disc of radius 0.5
    return std::nullopt;
  });
  std::string err;
  ASSERT_TRUE(cv.write_png(file("fill.png"), &err)) << err;
  Decoded d;
  ASSERT_TRUE(read_png(file("fill.png"), &d));
  const auto c = cv.to_px(0, 0);
  EXPECT_TRUE(eq(d.at(static_cast<int>(c[0]), static_cast<int>(c[1])), kRed));
  const auto in = cv.to_px(0.35, 0.3);  // r = 0.46
  EXPECT_TRUE(eq(d.at(static_cast<int>(std::lround(in[0])), static_cast<int>(std::lround(in[1]))),
                 kRed));
  const auto out = cv.to_px(0.6, 0.0);
  EXPECT_TRUE(eq(d.at(static_cast<int>(std::lround(out[0])), static_cast<int>(std::lround(out[1]))),
                 kWhite));
  EXPECT_TRUE(eq(d.at(5, 50), kWhite));   // outside the plot box
  EXPECT_TRUE(eq(d.at(95, 95), kWhite));

  // Every pixel of the box is visited with its centre: colour the whole box.
  Canvas all(100, 100, kWhite);
  all.set_view(-1, 1, -1, 1, 10, 10, 89, 89);
  all.fill_by([](double, double) -> std::optional<Rgb> { return kBlue; });
  ASSERT_TRUE(all.write_png(file("all.png"), &err)) << err;
  ASSERT_TRUE(read_png(file("all.png"), &d));
  EXPECT_TRUE(eq(d.at(10, 10), kBlue));
  EXPECT_TRUE(eq(d.at(89, 89), kBlue));
  EXPECT_TRUE(eq(d.at(9, 50), kWhite));
  EXPECT_TRUE(eq(d.at(90, 50), kWhite));
}

// fill_by_index visits the pixels fill_by visits, with the same world
// centres, numbered 0, 1, ... row by row: the index a caller stores what lies
// under a pixel by (the evaluation's field maps) must find it again.
TEST_F(ImageTest, FillByIndexNumbersThePlotBoxRowByRow) {
  Canvas cv(60, 40, kWhite);
  cv.set_view(-2, 2, -1, 1, 5, 3, 54, 34);  // box 50 x 32 px
  EXPECT_EQ(cv.plot_box_pixels(), 50u * 32u);
  std::vector<std::array<double, 2>> seen, seen_index;
  cv.fill_by([&](double x, double y) -> std::optional<Rgb> {
    seen.push_back({x, y});
    return std::nullopt;
  });
  std::size_t next = 0;
  bool in_order = true;
  cv.fill_by_index([&](std::size_t k, double x, double y) -> std::optional<Rgb> {
    in_order = in_order && k == next++;
    seen_index.push_back({x, y});
    return k == 0 || k == 50 ? std::optional<Rgb>(kRed) : std::nullopt;
  });
  EXPECT_TRUE(in_order);
  ASSERT_EQ(seen_index.size(), cv.plot_box_pixels());
  // index k is the box's pixel (5 + k % 50, 3 + k / 50), at that pixel's world point, in both fills
  std::vector<std::array<double, 2>> expected;
  for (std::size_t k = 0; k < cv.plot_box_pixels(); ++k)
    expected.push_back(cv.to_world(5.0 + static_cast<double>(k % 50), 3.0 + static_cast<double>(k / 50)));
  EXPECT_EQ(seen_index, expected);
  EXPECT_EQ(seen, expected);
  std::string err;
  ASSERT_TRUE(cv.write_png(file("index.png"), &err)) << err;
  Decoded d;
  ASSERT_TRUE(read_png(file("index.png"), &d));
  EXPECT_TRUE(eq(d.at(5, 3), kRed));   // k = 0: the box's top-left pixel
  EXPECT_TRUE(eq(d.at(5, 4), kRed));   // k = 50: the first of its second row
  EXPECT_TRUE(eq(d.at(6, 3), kWhite));
}

TEST_F(ImageTest, LinesPassThroughKnownPixels) {
  Canvas cv(50, 50, kWhite);
  cv.line_px(0, 0, 49, 49, kRed, 1);  // diagonal
  cv.line_px(5, 40, 45, 40, kBlue, 3);  // thick horizontal, rows 39..41
  cv.line_px(-1000, 20, 1e9, 20, kRed, 1);  // clipped, must not hang
  std::string err;
  ASSERT_TRUE(cv.write_png(file("lines.png"), &err)) << err;
  Decoded d;
  ASSERT_TRUE(read_png(file("lines.png"), &d));
  EXPECT_TRUE(eq(d.at(25, 25), kRed));
  EXPECT_TRUE(eq(d.at(26, 25), kWhite));
  EXPECT_TRUE(eq(d.at(20, 39), kBlue));
  EXPECT_TRUE(eq(d.at(20, 40), kBlue));
  EXPECT_TRUE(eq(d.at(20, 41), kBlue));
  EXPECT_TRUE(eq(d.at(20, 42), kWhite));
  EXPECT_TRUE(eq(d.at(0, 20), kRed));
  EXPECT_TRUE(eq(d.at(49, 20), kRed));

  // World-space line and polyline through the view.
  Canvas w(100, 100, kWhite);
  w.set_view(0, 10, 0, 10, 0, 0, 99, 99);
  w.polyline({{1, 1}, {9, 1}, {9, 9}}, kBlue, /*closed=*/true, 1);
  const auto p = w.to_px(5, 1);       // on the first edge
  const auto q = w.to_px(5, 5);       // on the closing diagonal
  const auto r = w.to_px(3, 7);       // inside the triangle, untouched
  ASSERT_TRUE(w.write_png(file("poly.png"), &err)) << err;
  ASSERT_TRUE(read_png(file("poly.png"), &d));
  auto at = [&](std::array<double, 2> v) {
    return d.at(static_cast<int>(std::lround(v[0])), static_cast<int>(std::lround(v[1])));
  };
  EXPECT_TRUE(eq(at(p), kBlue));
  EXPECT_TRUE(eq(at(q), kBlue));
  EXPECT_TRUE(eq(at(r), kWhite));
}

TEST_F(ImageTest, CircleMarkerRectAndText) {
  Canvas cv(120, 120, kWhite);
  cv.set_view(-1, 1, -1, 1, 0, 0, 119, 119);
  cv.circle(0, 0, 0.5, kRed, 1);
  cv.marker(0, 0, kBlue, 5);
  cv.rect_px(100, 100, 110, 110, kBlack, false);
  cv.text_px(2, 2, "Hi", kBlack, 2);
  std::string err;
  ASSERT_TRUE(cv.write_png(file("shapes.png"), &err)) << err;
  Decoded d;
  ASSERT_TRUE(read_png(file("shapes.png"), &d));
  const auto e = cv.to_px(0.5, 0);  // rightmost point of the circle
  EXPECT_TRUE(eq(d.at(static_cast<int>(std::lround(e[0])), static_cast<int>(std::lround(e[1]))),
                 kRed));
  const auto c = cv.to_px(0, 0);
  const int cx = static_cast<int>(std::lround(c[0])), cy = static_cast<int>(std::lround(c[1]));
  EXPECT_TRUE(eq(d.at(cx, cy), kBlue));
  EXPECT_TRUE(eq(d.at(cx + 2, cy + 2), kBlue));
  EXPECT_TRUE(eq(d.at(cx + 4, cy), kWhite));
  EXPECT_TRUE(eq(d.at(100, 105), kBlack));
  EXPECT_TRUE(eq(d.at(105, 105), kWhite));
  // 'H' at scale 2: its left stem covers columns 2-3 from row 2 down.
  EXPECT_TRUE(eq(d.at(2, 2), kBlack));
  EXPECT_TRUE(eq(d.at(3, 14), kBlack));
  EXPECT_TRUE(eq(d.at(4, 2), kWhite));  // gap between the stems
  EXPECT_EQ(text_width_px("Hi", 2), 22);
  EXPECT_EQ(text_height_px(2), 14);
}

TEST_F(ImageTest, ColormapEndpoints) {
  EXPECT_TRUE(eq(colormap(0.0, Colormap::Gray), kBlack));
  EXPECT_TRUE(eq(colormap(1.0, Colormap::Gray), kWhite));
  EXPECT_TRUE(eq(colormap(0.0, Colormap::Viridis), (Rgb{68, 1, 84})));
  EXPECT_TRUE(eq(colormap(1.0, Colormap::Viridis), (Rgb{253, 231, 37})));
  EXPECT_TRUE(eq(colormap(0.0, Colormap::Coolwarm), (Rgb{59, 76, 192})));
  EXPECT_TRUE(eq(colormap(1.0, Colormap::Coolwarm), (Rgb{180, 4, 38})));
  EXPECT_TRUE(eq(colormap(0.5, Colormap::Coolwarm), (Rgb{221, 221, 221})));
  // Clamped outside [0, 1]; NaN maps to the low end.
  EXPECT_TRUE(eq(colormap(-3.0), colormap(0.0)));
  EXPECT_TRUE(eq(colormap(7.0), colormap(1.0)));
  EXPECT_TRUE(eq(colormap(std::nan("")), colormap(0.0)));
  // Viridis brightens monotonically.
  auto lum = [](Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; };
  for (int k = 0; k < 20; ++k)
    EXPECT_LT(lum(colormap(k / 20.0)), lum(colormap((k + 1) / 20.0)));
}

TEST_F(ImageTest, ColorbarDrawsGradient) {
  Canvas cv(300, 300, kWhite);
  cv.colorbar_px(100, 50, 120, 250, -2.0, 3.0, "p [bar]", Colormap::Gray);
  std::string err;
  ASSERT_TRUE(cv.write_png(file("bar.png"), &err)) << err;
  Decoded d;
  ASSERT_TRUE(read_png(file("bar.png"), &d));
  EXPECT_GT(d.at(110, 52).r, 240);  // top = max = white
  EXPECT_LT(d.at(110, 248).r, 15);  // bottom = min = black
  EXPECT_NEAR(d.at(110, 150).r, 128, 3);
}

TEST_F(ImageTest, LinePlotProducesFile) {
  std::vector<Series> series(3);
  for (int k = 0; k < 3; ++k) {
    series[k].label = "series " + std::to_string(k);
    for (int i = 1; i <= 20; ++i) {
      series[k].x.push_back(i * 0.5);
      series[k].y.push_back(std::pow(10.0, -k) * std::exp(0.3 * i));
    }
  }
  series[2].markers = false;
  PlotOptions opts;
  opts.title = "Test plot";
  opts.xlabel = "x [-]";
  opts.ylabel = "y [-]";
  opts.log_y = true;
  opts.width_px = 640;
  opts.height_px = 480;
  std::string err;
  const std::string path = file("plot.png");
  ASSERT_TRUE(write_line_plot(path, series, opts, &err)) << err;
  Decoded d;
  ASSERT_TRUE(read_png(path, &d));
  EXPECT_EQ(d.w, 640);
  EXPECT_EQ(d.h, 480);
  // Shared default colour -> distinct tab10 colours: orange must appear.
  bool orange = false, blue = false;
  for (int y = 0; y < d.h; ++y)
    for (int x = 0; x < d.w; ++x) {
      orange = orange || eq(d.at(x, y), (Rgb{255, 127, 14}));
      blue = blue || eq(d.at(x, y), (Rgb{31, 119, 180}));
    }
  EXPECT_TRUE(orange);
  EXPECT_TRUE(blue);

  // Linear axes, empty and degenerate series are fine too.
  std::vector<Series> odd(2);
  odd[0].x = {1.0};
  odd[0].y = {2.0};
  PlotOptions lin;
  ASSERT_TRUE(write_line_plot(file("odd.png"), odd, lin, &err)) << err;
  ASSERT_TRUE(write_line_plot(file("empty.png"), {}, lin, &err)) << err;

  // Mismatched x/y and an unwritable path fail with a message.
  std::vector<Series> bad(1);
  bad[0].x = {1, 2};
  bad[0].y = {1};
  EXPECT_FALSE(write_line_plot(file("bad.png"), bad, lin, &err));
  EXPECT_FALSE(err.empty());
  const std::string missing = file("missing/plot.png");
  EXPECT_FALSE(write_line_plot(missing, series, opts, &err));
  EXPECT_NE(err.find(missing), std::string::npos) << err;
}
