#include "io/class_scores.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/error.h"
#include "testing.h"

namespace semap {
namespace {

// Random per-pixel distributions (normalised exponentials, like a softmax output).
ClassScores RandomScores(int w, int h, int labels, unsigned seed) {
  ClassScores s(w, h, labels);
  std::mt19937 rng(seed);
  std::normal_distribution<float> logit(0.0F, 2.0F);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      auto p = s.pixel(x, y);
      float sum = 0;
      for (float& v : p) sum += v = std::exp(logit(rng));
      for (float& v : p) v /= sum;
    }
  }
  return s;
}

float MaxAbsDifference(const ClassScores& a, const ClassScores& b) {
  float worst = 0;
  for (size_t i = 0; i < a.p.size(); ++i) worst = std::max(worst, std::abs(a.p[i] - b.p[i]));
  return worst;
}

// A version 1.0 .npy with the given header dict (padded like numpy) and raw data.
std::string Npy(const std::string& dict, const std::string& data) {
  std::string header = dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xFF);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

void Put(std::string& out, uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}

// A zip holding `content` uncompressed (method 0) under `name`, as np.savez writes it.
std::string StoredZip(const std::string& name, const std::string& content) {
  const uint32_t crc =
      crc32(0, reinterpret_cast<const Bytef*>(content.data()), static_cast<uInt>(content.size()));
  auto fields = [&](std::string& out) {
    Put(out, 20, 2), Put(out, 0, 2), Put(out, 0, 2), Put(out, 0, 2), Put(out, 0x21, 2);
    Put(out, crc, 4), Put(out, static_cast<uint32_t>(content.size()), 4);
    Put(out, static_cast<uint32_t>(content.size()), 4);
    Put(out, static_cast<uint32_t>(name.size()), 2), Put(out, 0, 2);
  };
  std::string zip = "PK\x03\x04";
  fields(zip);
  zip += name + content;
  const size_t central = zip.size();
  Put(zip, 0x02014b50, 4), Put(zip, 20, 2);
  fields(zip);
  Put(zip, 0, 2), Put(zip, 0, 2), Put(zip, 0, 2), Put(zip, 0, 4), Put(zip, 0, 4);
  zip += name;
  const size_t central_size = zip.size() - central;
  Put(zip, 0x06054b50, 4), Put(zip, 0, 2), Put(zip, 0, 2), Put(zip, 1, 2), Put(zip, 1, 2);
  Put(zip, static_cast<uint32_t>(central_size), 4), Put(zip, static_cast<uint32_t>(central), 4);
  Put(zip, 0, 2);
  return zip;
}

TEST(ClassScores, Uint8RoundTripQuantisesToHalfAStep) {
  testing::ScratchDir dir;
  const ClassScores scores = RandomScores(37, 23, 11, 1);
  for (const char* name : {"s.npy", "s.npz"}) {
    WriteClassScores(dir / name, scores);
    const ClassScores back = ReadClassScores(dir / name, 11);
    ASSERT_EQ(back.width, 37);
    ASSERT_EQ(back.height, 23);
    ASSERT_EQ(back.num_labels, 11);
    // Rounding to the nearest of 256 levels: at most half a step, plus float rounding.
    EXPECT_LE(MaxAbsDifference(scores, back), 0.5F / 255 + 1e-6F) << name;
  }
  // 1-byte values after a 64-byte-aligned header, exactly as numpy lays them out.
  EXPECT_EQ(std::filesystem::file_size(dir / "s.npy"), 128u + 37 * 23 * 11);
}

TEST(ClassScores, Float32RoundTripIsExact) {
  testing::ScratchDir dir;
  const ClassScores scores = RandomScores(19, 7, 4, 2);
  for (const char* name : {"f.npy", "f.NPZ"}) {
    WriteClassScores(dir / name, scores, ScoresEncoding::kFloat32);
    const ClassScores back = ReadClassScores(dir / name);
    EXPECT_EQ(back.p, scores.p) << name;
  }
}

// Scores that are not probabilities (NaN, infinite, negative, above 1) are refused, naming the
// file, the pixel and the label.
TEST(ClassScores, ScoresThatAreNotProbabilitiesAreRefused) {
  testing::ScratchDir dir;
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::infinity(), -0.25F, 1.5F}) {
    ClassScores scores = RandomScores(5, 3, 4, 1);
    scores.pixel(2, 1)[3] = bad;
    WriteClassScores(dir / "s.npz", scores, ScoresEncoding::kFloat32);
    const std::string error = testing::ErrorOf([&] { ReadClassScores(dir / "s.npz"); });
    EXPECT_NE(error.find("s.npz"), std::string::npos) << error;
    EXPECT_NE(error.find("label 3 at pixel (2, 1)"), std::string::npos) << error;
  }
}

TEST(ClassScores, NpyHeaderIsWhatNumpyWrites) {
  testing::ScratchDir dir;
  WriteClassScores(dir / "h.npy", ClassScores(3, 2, 5), ScoresEncoding::kFloat32);
  const std::string bytes = testing::ReadFile(dir / "h.npy");
  EXPECT_EQ(bytes, Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 5), }",
                       std::string(2 * 3 * 5 * 4, '\0')));
}

TEST(ClassScores, ReadsStoredEntriesOtherDtypesAndNames) {
  testing::ScratchDir dir;
  // float16 1.0, 0.5, 0.25, 0.125 and a subnormal (2^-24), shape (1, 1, 5) (a negative one is
  // refused: ScoresThatAreNotProbabilitiesAreRefused).
  std::string half;
  for (uint16_t h : {0x3C00, 0x3800, 0x3400, 0x3000, 0x0001}) Put(half, h, 2);
  const std::string npy = Npy("{'descr':'<f2','fortran_order':False,'shape':(1,1,5)}", half);
  testing::WriteFile(dir / "h.npz", StoredZip("scores.npy", npy));
  const ClassScores s = ReadClassScores(dir / "h.npz");
  EXPECT_EQ(s.p, (std::vector<float>{1.0F, 0.5F, 0.25F, 0.125F, std::ldexp(1.0F, -24)}));
  // np.savez(f, array) names the single array arr_0.
  testing::WriteFile(dir / "a.npz", StoredZip("arr_0.npy", npy));
  EXPECT_EQ(ReadClassScores(dir / "a.npz").num_labels, 5);
  // The container is recognised by its magic, not its extension.
  testing::WriteFile(dir / "plain.bin", npy);
  EXPECT_EQ(ReadClassScores(dir / "plain.bin").num_labels, 5);
}

TEST(ClassScores, EveryTruncationIsAnErrorNamingTheFile) {
  testing::ScratchDir dir;
  for (const char* name : {"t.npy", "t.npz"}) {
    WriteClassScores(dir / name, RandomScores(5, 4, 3, 3));
    const std::string bytes = testing::ReadFile(dir / name);
    const auto cut = dir / (std::string("cut_") + name);
    for (size_t n = 0; n < bytes.size(); ++n) {
      testing::WriteFile(cut, bytes.substr(0, n));
      const std::string error = testing::ErrorOf([&] { ReadClassScores(cut); });
      ASSERT_EQ(error.rfind(cut.string(), 0), 0u) << name << " cut at " << n << ": " << error;
    }
  }
}

TEST(ClassScores, MalformedFilesAreRejected) {
  testing::ScratchDir dir;
  const std::string data(2 * 2 * 3, '\x10');
  auto error_of = [&](const std::string& bytes) {
    testing::WriteFile(dir / "m.npy", bytes);
    return testing::ErrorOf([&] { ReadClassScores(dir / "m.npy", 3); });
  };
  const std::string prefix = (dir / "m.npy").string() + ": ";
  EXPECT_EQ(error_of("hello world, not numpy"),
            prefix + "neither a NumPy .npy file nor a .npz archive (bad magic)");
  EXPECT_EQ(error_of(Npy("{'descr': '|u1', 'fortran_order': True, 'shape': (2, 2, 3), }", data)),
            prefix + "the array is in Fortran order; save it in C order (np.ascontiguousarray)");
  EXPECT_EQ(error_of(Npy("{'descr': '|u1', 'fortran_order': False, 'shape': (4, 3), }", data)),
            prefix + "expected a 3-dimensional array (height, width, labels), found 2 dimensions");
  EXPECT_EQ(error_of(Npy("{'descr': '|u1', 'fortran_order': False, 'shape': (4294967296, "
                         "4294967296, 3), }",
                         data)),
            prefix + "the array is too large for class scores");
  EXPECT_EQ(
      error_of(Npy("{'descr': '|u1', 'fortran_order': False, 'shape': (99999999999999999999999, "
                   "1, 3), }",
                   data))
          .find("dimension too large"),
      prefix.size() + std::strlen("malformed .npy header: "));
  EXPECT_NE(error_of(Npy("{'descr': '>f4', 'fortran_order': False, 'shape': (2, 2, 3), }", data))
                .find("unsupported dtype '>f4'"),
            std::string::npos);
  EXPECT_NE(error_of(Npy("{'descr': '|u1', 'shape': (2, 2, 3), }", data))
                .find("needs 'descr', 'fortran_order' and 'shape'"),
            std::string::npos);
  EXPECT_NE(
      error_of(Npy("{'descr': '|u1', 'fortran_order': False, 'shape': (2, 2, 3), }", data + "x"))
          .find("trailing bytes"),
      std::string::npos);
  EXPECT_EQ(error_of(Npy("{'descr': '|u1', 'fortran_order': False, 'shape': (2, 3, 2), }", data)),
            prefix + "holds scores of 2 labels, expected 3");
  EXPECT_NE(error_of(Npy("{'descr': '|u1', 'fortran_order': False, 'shape': (2, 0, 3), }", ""))
                .find("empty dimension"),
            std::string::npos);
}

TEST(ClassScores, CorruptArchivesAreRejected) {
  testing::ScratchDir dir;
  WriteClassScores(dir / "c.npz", RandomScores(8, 8, 3, 4));
  std::string zip = testing::ReadFile(dir / "c.npz");
  zip[40] = static_cast<char>(zip[40] ^ 0x55);  // inside the deflate stream
  testing::WriteFile(dir / "c.npz", zip);
  const std::string error = testing::ErrorOf([&] { ReadClassScores(dir / "c.npz"); });
  EXPECT_EQ(error.rfind((dir / "c.npz").string() + " (scores.npy): ", 0), 0u) << error;
  testing::WriteFile(dir / "other.npz", StoredZip("a.npy", "not an array at all"));
  EXPECT_NE(testing::ErrorOf([&] { ReadClassScores(dir / "other.npz"); }).find("bad magic"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              WriteClassScores(dir / "s.png", ClassScores(1, 1, 1));
            }).find("written as .npy or .npz"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
