// dgkit::sample image reading: the PNG decoder (decode_png) and read_rgb give exactly the pixels
// of cv::imread(IMREAD_COLOR) + BGR -> RGB, on every PNG variant (the ones decoded here and the
// ones left to OpenCV), on the real images of samples/, on damaged files (a DataError naming
// the file, never a crash), and through DataSource, whose planes are imread + INTER_AREA.
#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/sample/image.hpp"
#include "dgkit/sample/source.hpp"
#include "synthetic.hpp"

namespace dgkit::sample {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// --- a PNG writer of our own, so every variant can be made (filters, IDAT splits, Adam7) ---
struct PngSpec {
  int width = 0, height = 0, colour = 2, depth = 8;
  bool interlaced = false;
  int filter = -1;                     // every row's filter type, or -1: row k of a pass gets k % 5
  std::size_t idat_bytes = 0;          // the zlib stream split into IDAT chunks of this size (0: one)
  Bytes palette, trns;                 // PLTE and tRNS contents, when not empty
  std::vector<std::uint16_t> samples;  // height × width × channels, each < 2^depth
};

int channels(int colour) { return colour == 2 ? 3 : colour == 4 ? 2 : colour == 6 ? 4 : 1; }

void put32(Bytes& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(std::uint8_t(v >> s));
}

void chunk(Bytes& png, const char* type, const Bytes& data) {
  put32(png, std::uint32_t(data.size()));
  const std::size_t at = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  put32(png, std::uint32_t(crc32(0, png.data() + at, uInt(data.size() + 4))));
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

// Appends one row (filter byte, filtered bytes) given the unfiltered row and the one above.
void filtered_row(Bytes& out, const Bytes& row, const Bytes& prev, std::size_t bpp, int f) {
  out.push_back(std::uint8_t(f));
  for (std::size_t i = 0; i < row.size(); ++i) {
    const int a = i >= bpp ? row[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
    const int pred = f == 1 ? a : f == 2 ? b : f == 3 ? (a + b) / 2 : f == 4 ? paeth(a, b, c) : 0;
    out.push_back(std::uint8_t(row[i] - pred));
  }
}

// The packed bytes of the pixels (x0 + k dx, y) for k = 0, 1, ...
Bytes packed_row(const PngSpec& s, int y, int x0, int dx) {
  const int ch = channels(s.colour);
  Bytes row;
  int bits = 0, acc = 0;
  for (int x = x0; x < s.width; x += dx)
    for (int c = 0; c < ch; ++c) {
      const int v = s.samples[(std::size_t(y) * s.width + x) * ch + c];
      if (s.depth == 16) {
        row.push_back(std::uint8_t(v >> 8));
        row.push_back(std::uint8_t(v));
      } else if (s.depth == 8) {
        row.push_back(std::uint8_t(v));
      } else {
        acc = acc << s.depth | v;
        if ((bits += s.depth) == 8) row.push_back(std::uint8_t(acc)), bits = acc = 0;
      }
    }
  if (bits > 0) row.push_back(std::uint8_t(acc << (8 - bits)));
  return row;
}

Bytes encode_png(const PngSpec& s) {
  static const int kPass[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                  {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  const std::size_t bpp = std::max<std::size_t>(1, std::size_t(channels(s.colour) * s.depth / 8));
  Bytes raw;
  for (int p = 0; p < (s.interlaced ? 7 : 1); ++p) {
    const int* q = s.interlaced ? kPass[p] : kPass[6];
    const int x0 = s.interlaced ? q[0] : 0, y0 = s.interlaced ? q[1] : 0, dx = s.interlaced ? q[2] : 1,
              dy = s.interlaced ? q[3] : 1;
    if (x0 >= s.width) continue;
    Bytes prev;
    for (int y = y0, k = 0; y < s.height; y += dy, ++k) {
      const Bytes row = packed_row(s, y, x0, dx);
      if (prev.empty()) prev.assign(row.size(), 0);
      filtered_row(raw, row, prev, bpp, s.filter >= 0 ? s.filter : k % 5);
      prev = row;
    }
  }
  Bytes z(compressBound(uLong(raw.size())));
  uLongf zn = uLongf(z.size());
  compress2(z.data(), &zn, raw.data(), uLong(raw.size()), 6);
  z.resize(zn);
  Bytes png{137, 80, 78, 71, 13, 10, 26, 10}, ihdr;
  put32(ihdr, std::uint32_t(s.width));
  put32(ihdr, std::uint32_t(s.height));
  ihdr.insert(ihdr.end(), {std::uint8_t(s.depth), std::uint8_t(s.colour), 0, 0, std::uint8_t(s.interlaced)});
  chunk(png, "IHDR", ihdr);
  chunk(png, "tEXt", Bytes{'C', 'o', 'm', 'm', 'e', 'n', 't', 0, 'd', 'g', 'k', 'i', 't'});  // ancillary: skipped
  if (!s.palette.empty()) chunk(png, "PLTE", s.palette);
  if (!s.trns.empty()) chunk(png, "tRNS", s.trns);
  const std::size_t step = s.idat_bytes ? s.idat_bytes : z.size();
  for (std::size_t at = 0; at < z.size(); at += step)
    chunk(png, "IDAT",
          Bytes(z.begin() + std::ptrdiff_t(at), z.begin() + std::ptrdiff_t(std::min(z.size(), at + step))));
  chunk(png, "IEND", {});
  return png;
}

// Pixels with structure (gradients, so the filters predict) and noise (so they do not).
PngSpec image(int w, int h, int colour, int depth, std::uint32_t seed) {
  PngSpec s;
  s.width = w;
  s.height = h;
  s.colour = colour;
  s.depth = depth;
  std::mt19937 rng(seed);
  const int ch = channels(colour), top = (1 << depth) - 1;
  const int levels = colour == 3 ? std::min(top + 1, 40) : top + 1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < ch; ++c) {
        const int smooth = (x * 7 + y * 3 + c * 50) % levels;
        s.samples.push_back(std::uint16_t((x + y) % 3 == 0 ? int(rng() % std::uint32_t(levels)) : smooth));
      }
  if (colour == 3)
    for (int e = 0; e < levels; ++e)
      s.palette.insert(s.palette.end(), {std::uint8_t(e * 6), std::uint8_t(255 - e * 5), std::uint8_t(e * 37)});
  return s;
}

// The reference: OpenCV's decode of the same bytes, as RGB.
Bytes opencv_rgb(const Bytes& png) {
  const cv::Mat bgr = cv::imdecode(png, cv::IMREAD_COLOR);
  if (bgr.empty()) return {};
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return Bytes(rgb.data, rgb.data + rgb.total() * 3);
}

Bytes opencv_rgb(const fs::path& file) {
  const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) return {};
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return Bytes(rgb.data, rgb.data + rgb.total() * 3);
}

struct PngFiles : ::testing::Test {
  fs::path dir;
  void SetUp() override { dir = test::temp_dir("png-decode"); }
  void TearDown() override { fs::remove_all(dir); }
  fs::path write(const std::string& name, const Bytes& b) {
    std::ofstream(dir / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    return dir / name;
  }
};

TEST_F(PngFiles, EveryVariantDecodedHereIsImreadBitForBit) {
  int n = 0;
  for (int colour : {0, 2, 3, 4, 6})
    for (int filter : {0, 1, 2, 3, 4, -1})
      for (auto [w, h] : {std::pair{1, 1}, {7, 5}, {33, 9}}) {
        PngSpec s = image(w, h, colour, 8, std::uint32_t(n));
        s.filter = filter;
        s.idat_bytes = n % 2 ? 17 : 0;  // many IDAT chunks, or one
        if (n % 3 == 0) s.trns = colour == 3 ? Bytes{0, 128, 255} : colour == 0 ? Bytes{0, 3} : Bytes{};
        if (colour == 2 && n % 3 == 0) s.trns = {0, 1, 0, 2, 0, 3};
        const Bytes png = encode_png(s);
        RgbImage got;
        ASSERT_TRUE(decode_png(png.data(), png.size(), got)) << "colour " << colour << " filter " << filter;
        EXPECT_EQ(got.width, w);
        EXPECT_EQ(got.height, h);
        const Bytes want = opencv_rgb(png);
        ASSERT_FALSE(want.empty());
        EXPECT_EQ(got.pixels, want) << "colour " << colour << " filter " << filter << " " << w << "x" << h;
        EXPECT_EQ(read_rgb(write("v.png", png)).pixels, want);
        ++n;
      }
}

TEST_F(PngFiles, VariantsLeftToOpenCvReadAsImread) {
  std::vector<PngSpec> specs;
  for (int colour : {0, 2, 4, 6}) specs.push_back(image(13, 6, colour, 16, 1));
  for (int depth : {1, 2, 4}) {
    specs.push_back(image(13, 6, 0, depth, 2));
    specs.push_back(image(13, 6, 3, depth, 3));
  }
  for (int colour : {0, 2, 3, 6}) {
    specs.push_back(image(19, 11, colour, 8, 4));
    specs.back().interlaced = true;
    specs.back().filter = 0;
  }
  specs.push_back(image(24, 12, 3, 8, 6));
  specs.back().palette.resize(3 * 30);  // indices 30..39 beyond the palette: libpng's call
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const Bytes png = encode_png(specs[k]);
    RgbImage fast;
    EXPECT_FALSE(decode_png(png.data(), png.size(), fast)) << "variant " << k;
    const fs::path f = write("o" + std::to_string(k) + ".png", png);
    const Bytes want = opencv_rgb(f);
    ASSERT_FALSE(want.empty()) << "variant " << k;
    EXPECT_EQ(read_rgb(f).pixels, want) << "variant " << k;
  }
}

// The real camera images of samples/ (KITTI RGB with every filter type, RobotCar 8-bit Bayer
// gray, CARLA RGB): decoded here, each exactly as imread.
TEST(PngDecode, RealImagesOfTheSamplesAreImreadBitForBit) {
  int n = 0;
  for (const char* d :
       {"kitti/2011_09_26/2011_09_26_drive_0000_sync/image_02/data", "robotcar/2014-12-09-13-21-02/stereo/centre",
        "carla/Town01_route0/rgb", "carla/recorder/images"}) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(fs::path(DGKIT_SAMPLES_DIR) / d)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (std::size_t k = 0; k < files.size(); k += 25, ++n) {
      const std::string text = read_file(files[k]);
      RgbImage got;
      ASSERT_TRUE(decode_png(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), got)) << files[k];
      EXPECT_EQ(got.pixels, opencv_rgb(files[k])) << files[k];
    }
  }
  EXPECT_GE(n, 16);
}

TEST_F(PngFiles, DamagedFilesAreDataErrorsNamingTheFile) {
  const Bytes good = encode_png(image(40, 20, 2, 8, 5));
  std::vector<std::pair<std::string, Bytes>> bad{
      {"empty", {}},
      {"signature-only", Bytes(good.begin(), good.begin() + 8)},
      {"half", Bytes(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2))},
      {"wrong-magic", good}};
  bad.back().second[1] = 'Q';
  for (const auto& [name, bytes] : bad) {
    const fs::path f = write(name + ".png", bytes);
    try {
      read_rgb(f);
      ADD_FAILURE() << name << ": no error";
    } catch (const DataError& e) {
      EXPECT_EQ(e.file(), f.string()) << name;
      EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << name << ": " << e.what();
    }
  }
  EXPECT_THROW(read_rgb(dir / "missing.png"), DataError);
}

// Recomputes every whole chunk's CRC-32, so a flipped byte reaches the checks behind it.
void fix_crcs(Bytes& b) {
  for (std::size_t pos = 8; pos + 12 <= b.size();) {
    const std::size_t len =
        std::size_t(b[pos]) << 24 | std::size_t(b[pos + 1]) << 16 | std::size_t(b[pos + 2]) << 8 | b[pos + 3];
    if (len > b.size() - pos - 12) return;
    const auto crc = std::uint32_t(crc32(0, b.data() + pos + 4, uInt(len + 4)));
    for (int k = 0; k < 4; ++k) b[pos + 8 + len + std::size_t(k)] = std::uint8_t(crc >> (24 - 8 * k));
    pos += 12 + len;
  }
}

// Flipped bytes anywhere (lengths, IHDR fields, zlib data and its Adler-32, PLTE), with the
// CRCs left wrong or made right again, and truncations: the fast path declines what does not
// check out and OpenCV then gives its pixels or a DataError; what it accepts is imread's.
TEST_F(PngFiles, CorruptBytesGiveImreadsPixelsOrADataError) {
  for (const Bytes& good : {encode_png(image(24, 12, 2, 8, 7)), encode_png(image(24, 12, 3, 8, 6))}) {
    std::mt19937 rng(11);
    for (int k = 0; k < 300; ++k) {
      Bytes b = good;
      b[8 + rng() % (b.size() - 8)] ^= std::uint8_t(1 + rng() % 255);
      if (k % 2 == 0) fix_crcs(b);
      if (k % 5 == 0) b.resize(b.size() - rng() % 40);
      const fs::path f = write("c.png", b);
      const Bytes want = opencv_rgb(f);
      try {
        EXPECT_EQ(read_rgb(f).pixels, want) << "case " << k;
      } catch (const DataError& e) {
        EXPECT_TRUE(want.empty()) << "case " << k << ": " << e.what();
        EXPECT_EQ(e.file(), f.string());
      }
    }
  }
}

// DataSource's planes (camera + PNG crop) against the reader before the decoder: imread,
// BGR -> RGB, INTER_AREA to the sample size, planes R, G, B.
TEST_F(PngFiles, DataSourcePlanesAreImreadAndInterAreaBitForBit) {
  const fs::path root = dir / "ds";
  DatasetWriter w(root);
  Manifest m;
  m.source_kind = "synthetic";
  m.origin = {51.76, -1.26, 0};
  std::vector<Sequence> seqs{test::make_sequence("a", "x", 40, 0.1, test::straight(5, 0.3))};
  m.sequences.push_back(seqs[0].info);
  std::ofstream index;
  fs::create_directories(root / "routemaps/png");
  index.open(root / "routemaps/png/index.csv");
  index << "sequence,index,image\n";
  for (const auto& f : seqs[0].frames) {
    PngSpec cam = image(64 + int(f.index % 3), 32, f.index % 2 ? 2 : 0, 8, std::uint32_t(f.index));
    w.put_file(f.image, encode_png(cam));
    const std::string crop = "routemaps/png/a/" + std::to_string(f.index) + ".png";
    fs::create_directories(root / "routemaps/png/a");
    const Bytes cb = encode_png(image(96, 48, 2, 8, std::uint32_t(100 + f.index)));
    std::ofstream(root / crop, std::ios::binary)
        .write(reinterpret_cast<const char*>(cb.data()), std::streamsize(cb.size()));
    index << "a," << f.index << "," << crop << "\n";
  }
  index.close();
  w.commit(m, seqs);
  SourceOptions so;
  so.width = 24;
  so.height = 12;
  so.cache_images = false;
  DataSource src(std::make_shared<const Dataset>(read_dataset(root)), so, true);
  ASSERT_EQ(src.samples().size(), 40u);
  const auto reference = [&](const fs::path& file, std::uint8_t* out) {
    cv::Mat r, bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
    cv::resize(bgr, r, cv::Size(so.width, so.height), 0, 0, cv::INTER_AREA);
    const std::size_t plane = std::size_t(so.width) * so.height;
    for (std::size_t p = 0; p < plane; ++p)
      for (int c = 0; c < 3; ++c) out[std::size_t(c) * plane + p] = r.data[3 * p + std::size_t(2 - c)];
  };
  Bytes got(src.image_bytes()), want(src.image_bytes());
  for (std::size_t i = 0; i < src.samples().size(); ++i) {
    const auto& f = seqs[0].frames[src.samples()[i].frame];
    src.load_planes(i, got.data());
    reference(root / f.image, want.data());
    reference(root / ("routemaps/png/a/" + std::to_string(f.index) + ".png"), want.data() + 3 * 24 * 12);
    ASSERT_EQ(got, want) << "sample " << i;
  }
}

}  // namespace
}  // namespace dgkit::sample
