#include "io/class_scores.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <ostream>

#include "core/error.h"
#include "io/atomic_file.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little,
              "the .npy reader/writer assumes a little-endian host");

constexpr char kNpyMagic[] = "\x93NUMPY";
constexpr size_t kNpyMagicSize = 6;
constexpr char kZipLocalMagic[] = "PK\x03\x04";
constexpr const char* kNpzEntry = "scores.npy";
// A ClassScores indexes with int dimensions and holds floats; anything larger is not an image.
constexpr uint64_t kMaxValues = uint64_t{1} << 31;

// ---- .npy -------------------------------------------------------------------------------

struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<uint64_t> shape;
};

// The header is a Python dict literal, e.g. "{'descr': '<f4', 'fortran_order': False,
// 'shape': (360, 480, 11), }"; this parser accepts exactly the literals such a dict can hold.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& source) : s_(text), source_(source) {}

  NpyHeader Parse() {
    NpyHeader h;
    bool has_descr = false, has_order = false, has_shape = false;
    Expect('{');
    while (!Accept('}')) {
      const std::string key = String();
      Expect(':');
      if (key == "descr") {
        h.descr = String(), has_descr = true;
      } else if (key == "fortran_order") {
        h.fortran_order = Bool(), has_order = true;
      } else if (key == "shape") {
        h.shape = Tuple(), has_shape = true;
      } else {
        Fail("unexpected key '" + key + "'");
      }
      if (!Accept(',')) {
        Expect('}');
        break;
      }
    }
    if (!has_descr || !has_order || !has_shape) {
      Fail("the header needs 'descr', 'fortran_order' and 'shape'");
    }
    return h;
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw Error(source_, "malformed .npy header: " + problem + " in \"" +
                             std::string(s_.substr(0, 200)) + "\"");
  }
  void SkipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool Accept(char c) {
    SkipSpace();
    if (pos_ < s_.size() && s_[pos_] == c) return ++pos_, true;
    return false;
  }
  void Expect(char c) {
    if (!Accept(c)) Fail(std::string("expected '") + c + "'");
  }
  std::string String() {
    SkipSpace();
    if (pos_ >= s_.size() || (s_[pos_] != '\'' && s_[pos_] != '"')) Fail("expected a string");
    const char quote = s_[pos_++];
    const size_t end = s_.find(quote, pos_);
    if (end == std::string_view::npos) Fail("unterminated string");
    std::string out(s_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return out;
  }
  bool Bool() {
    SkipSpace();
    for (const auto& [word, value] : {std::pair{"True", true}, std::pair{"False", false}}) {
      if (s_.substr(pos_, std::strlen(word)) == word) return pos_ += std::strlen(word), value;
    }
    Fail("expected True or False");
  }
  std::vector<uint64_t> Tuple() {
    Expect('(');
    std::vector<uint64_t> out;
    while (!Accept(')')) {
      SkipSpace();
      if (pos_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
        Fail("expected a dimension");
      }
      uint64_t v = 0;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
        if (v > kMaxValues) Fail("dimension too large");
        v = v * 10 + (s_[pos_++] - '0');
      }
      out.push_back(v);
      if (!Accept(',')) {
        Expect(')');
        break;
      }
    }
    return out;
  }

  std::string_view s_;
  std::string source_;
  size_t pos_ = 0;
};

uint32_t LittleEndian(const unsigned char* p, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

float HalfToFloat(uint16_t h) {
  const int sign = h >> 15, exponent = (h >> 10) & 0x1F, mantissa = h & 0x3FF;
  float v;
  if (exponent == 0) {
    v = std::ldexp(static_cast<float>(mantissa), -24);  // subnormal
  } else if (exponent == 31) {
    v = mantissa ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
  } else {
    v = std::ldexp(static_cast<float>(mantissa | 0x400), exponent - 25);
  }
  return sign ? -v : v;
}

ClassScores ParseNpy(std::string_view bytes, const std::string& source, int expected_labels) {
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < kNpyMagicSize + 4 || bytes.substr(0, kNpyMagicSize) != kNpyMagic) {
    throw Error(source, bytes.size() < kNpyMagicSize + 4 ? "truncated .npy file (no header)"
                                                         : "not a NumPy .npy file (bad magic)");
  }
  const int major = u[6];
  if (major < 1 || major > 3) {
    throw Error(source, "unsupported .npy format version " + std::to_string(major));
  }
  const size_t length_bytes = major == 1 ? 2 : 4;
  const size_t header_start = 8 + length_bytes;
  if (bytes.size() < header_start) throw Error(source, "truncated .npy header");
  const uint64_t header_len = LittleEndian(u + 8, static_cast<int>(length_bytes));
  if (bytes.size() - header_start < header_len) throw Error(source, "truncated .npy header");
  const NpyHeader h = HeaderParser(bytes.substr(header_start, header_len), source).Parse();

  if (h.fortran_order) {
    throw Error(source, "the array is in Fortran order; save it in C order (np.ascontiguousarray)");
  }
  if (h.shape.size() != 3) {
    throw Error(source, "expected a 3-dimensional array (height, width, labels), found " +
                            std::to_string(h.shape.size()) + " dimensions");
  }
  size_t item = 0;
  if (h.descr == "|u1" || h.descr == "<u1") item = 1;
  if (h.descr == "<f2") item = 2;
  if (h.descr == "<f4") item = 4;
  if (h.descr == "<f8") item = 8;
  if (item == 0) {
    throw Error(source, "unsupported dtype '" + h.descr +
                            "' (expected uint8 '|u1' or little-endian float '<f2', '<f4', '<f8')");
  }
  uint64_t values = 1;
  for (uint64_t d : h.shape) {
    if (d == 0) throw Error(source, "the array has an empty dimension");
    if (d > kMaxValues || values * d > kMaxValues) {
      throw Error(source, "the array is too large for class scores");
    }
    values *= d;
  }
  const std::string_view data = bytes.substr(header_start + header_len);
  if (data.size() != values * item) {
    throw Error(source, (data.size() < values * item ? "truncated: " : "trailing bytes: ") +
                            std::string("the header promises ") + std::to_string(values * item) +
                            " data bytes but the file holds " + std::to_string(data.size()));
  }
  const int height = static_cast<int>(h.shape[0]), width = static_cast<int>(h.shape[1]);
  const int labels = static_cast<int>(h.shape[2]);
  if (expected_labels > 0 && labels != expected_labels) {
    throw Error(source, "holds scores of " + std::to_string(labels) + " labels, expected " +
                            std::to_string(expected_labels));
  }
  ClassScores scores(width, height, labels);
  const auto* d = reinterpret_cast<const unsigned char*>(data.data());
  float* out = scores.p.data();
  switch (item) {
    case 1:
      for (uint64_t i = 0; i < values; ++i) out[i] = d[i] * (1.0F / 255);
      break;
    case 2:
      for (uint64_t i = 0; i < values; ++i) {
        out[i] = HalfToFloat(static_cast<uint16_t>(LittleEndian(d + 2 * i, 2)));
      }
      break;
    case 4:
      std::memcpy(out, d, values * 4);
      break;
    default:
      for (uint64_t i = 0; i < values; ++i) {
        double v;
        std::memcpy(&v, d + 8 * i, 8);
        out[i] = static_cast<float>(v);
      }
  }
  // Probabilities: finite and in [0, 1] (a little float slack above 1).
  for (uint64_t i = 0; item > 1 && i < values; ++i) {
    if (out[i] >= 0.0F && out[i] <= 1.0F + 1e-5F) continue;
    const uint64_t pixel = i / labels;
    throw Error(source, "the score of label " + std::to_string(i % labels) + " at pixel (" +
                            std::to_string(pixel % width) + ", " + std::to_string(pixel / width) +
                            ") is " + std::to_string(out[i]) +
                            "; class scores are probabilities in [0, 1]");
  }
  return scores;
}

std::string NpyBytes(const ClassScores& scores, ScoresEncoding encoding) {
  SEMAP_CHECK(scores.width > 0 && scores.height > 0 && scores.num_labels > 0 &&
              scores.p.size() ==
                  static_cast<size_t>(scores.width) * scores.height * scores.num_labels)
      << "malformed ClassScores " << scores.width << "x" << scores.height << "x"
      << scores.num_labels << " with " << scores.p.size() << " values";
  const bool u8 = encoding == ScoresEncoding::kUint8;
  std::string header = std::string("{'descr': '") + (u8 ? "|u1" : "<f4") +
                       "', 'fortran_order': False, 'shape': (" + std::to_string(scores.height) +
                       ", " + std::to_string(scores.width) + ", " +
                       std::to_string(scores.num_labels) + "), }";
  // Version 1.0: 10 bytes of preamble, the header padded with spaces and ended by '\n' so that
  // the data starts 64-byte aligned, as numpy writes it.
  const size_t total = (10 + header.size() + 1 + 63) / 64 * 64;
  header.append(total - 10 - header.size() - 1, ' ');
  header.push_back('\n');
  std::string out(kNpyMagic, kNpyMagicSize);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xFF);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  const size_t values = scores.p.size();
  const size_t data_start = out.size();
  out.resize(data_start + values * (u8 ? 1 : 4));
  if (u8) {
    auto* d = reinterpret_cast<unsigned char*>(out.data() + data_start);
    for (size_t i = 0; i < values; ++i) {
      const float v = std::clamp(scores.p[i], 0.0F, 1.0F);  // NaN maps to 0 below
      d[i] = static_cast<unsigned char>(v == v ? std::lround(v * 255) : 0);
    }
  } else {
    std::memcpy(out.data() + data_start, scores.p.data(), values * 4);
  }
  return out;
}

// ---- .npz (zip) -------------------------------------------------------------------------

void Put(std::string& out, uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}

std::string Deflate(const std::string& raw, const fs::path& path) {
  z_stream z{};
  // Raw deflate (negative window bits): zip stores no zlib header. Level 1 because scores are
  // written for every frame and the higher levels gain little on smooth probability maps.
  if (deflateInit2(&z, 1, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw Error(path, "cannot initialise zlib");
  }
  std::string out(deflateBound(&z, raw.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(raw.data()));
  z.avail_in = static_cast<uInt>(raw.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (status != Z_STREAM_END) throw Error(path, "zlib could not compress the scores");
  return out;
}

std::string NpzBytes(const std::string& npy, const fs::path& path) {
  if (npy.size() >= 0xFFFFFFFFu) throw Error(path, "scores too large for a .npz (no zip64)");
  const std::string compressed = Deflate(npy, path);
  const uint32_t crc = crc32_z(0, reinterpret_cast<const Bytef*>(npy.data()), npy.size());
  const std::string name = kNpzEntry;
  // Fields shared by the local header and the central directory entry: version needed 2.0, no
  // flags, deflate, a fixed DOS time (1980-01-01 00:00) so identical scores give identical files.
  auto common = [&](std::string& out) {
    Put(out, 20, 2);
    Put(out, 0, 2);
    Put(out, 8, 2);
    Put(out, 0, 2);
    Put(out, (1 << 5) | 1, 2);
    Put(out, crc, 4);
    Put(out, static_cast<uint32_t>(compressed.size()), 4);
    Put(out, static_cast<uint32_t>(npy.size()), 4);
    Put(out, static_cast<uint32_t>(name.size()), 2);
    Put(out, 0, 2);  // extra field length
  };
  std::string out = kZipLocalMagic;
  common(out);
  out += name;
  out += compressed;
  const size_t central_start = out.size();
  Put(out, 0x02014b50, 4);
  Put(out, 20, 2);  // version made by
  common(out);
  Put(out, 0, 2);  // comment length
  Put(out, 0, 2);  // disk number
  Put(out, 0, 2);  // internal attributes
  Put(out, 0, 4);  // external attributes
  Put(out, 0, 4);  // local header offset
  out += name;
  const size_t central_size = out.size() - central_start;
  if (out.size() >= 0xFFFFFFFFu) throw Error(path, "scores too large for a .npz (no zip64)");
  Put(out, 0x06054b50, 4);
  Put(out, 0, 2);
  Put(out, 0, 2);
  Put(out, 1, 2);
  Put(out, 1, 2);
  Put(out, static_cast<uint32_t>(central_size), 4);
  Put(out, static_cast<uint32_t>(central_start), 4);
  Put(out, 0, 2);
  return out;
}

struct ZipEntry {
  std::string name;
  int method = 0;
  uint32_t crc = 0;
  uint64_t compressed = 0, uncompressed = 0, local_offset = 0;
};

// Reads the central directory (sizes there are right even when the local headers defer them to
// a data descriptor, as streaming writers do), with the zip64 extra field numpy's writer adds.
std::vector<ZipEntry> ZipDirectory(std::string_view zip, const fs::path& path) {
  const auto* u = reinterpret_cast<const unsigned char*>(zip.data());
  auto fail = [&](const std::string& problem) -> Error {
    return Error(path, "malformed .npz (zip) file: " + problem);
  };
  if (zip.size() < 22) throw fail("truncated");
  size_t eocd = std::string_view::npos;
  const size_t lowest = zip.size() > 22 + 0xFFFF ? zip.size() - 22 - 0xFFFF : 0;
  for (size_t i = zip.size() - 22 + 1; i-- > lowest;) {
    if (LittleEndian(u + i, 4) == 0x06054b50) {
      eocd = i;
      break;
    }
  }
  if (eocd == std::string_view::npos) throw fail("no end of central directory (truncated?)");
  const uint32_t count = LittleEndian(u + eocd + 10, 2);
  uint64_t pos = LittleEndian(u + eocd + 16, 4);
  std::vector<ZipEntry> entries;
  for (uint32_t k = 0; k < count; ++k) {
    if (pos + 46 > zip.size() || LittleEndian(u + pos, 4) != 0x02014b50) {
      throw fail("bad central directory");
    }
    ZipEntry e;
    e.method = static_cast<int>(LittleEndian(u + pos + 10, 2));
    e.crc = LittleEndian(u + pos + 16, 4);
    e.compressed = LittleEndian(u + pos + 20, 4);
    e.uncompressed = LittleEndian(u + pos + 24, 4);
    const uint32_t name_len = LittleEndian(u + pos + 28, 2);
    const uint32_t extra_len = LittleEndian(u + pos + 30, 2);
    const uint32_t comment_len = LittleEndian(u + pos + 32, 2);
    e.local_offset = LittleEndian(u + pos + 42, 4);
    if (pos + 46 + name_len + extra_len + comment_len > zip.size()) throw fail("truncated");
    e.name.assign(zip.substr(pos + 46, name_len));
    // Zip64: the values stored as 0xFFFFFFFF follow in this order in extra field 0x0001.
    for (uint64_t x = pos + 46 + name_len; x + 4 <= pos + 46 + name_len + extra_len;) {
      const uint32_t id = LittleEndian(u + x, 2), size = LittleEndian(u + x + 2, 2);
      if (x + 4 + size > pos + 46 + name_len + extra_len) throw fail("bad extra field");
      if (id == 1) {
        uint64_t at = x + 4;
        for (uint64_t* field : {&e.uncompressed, &e.compressed, &e.local_offset}) {
          if (*field != 0xFFFFFFFFu) continue;
          if (at + 8 > x + 4 + size) throw fail("bad zip64 field");
          *field = LittleEndian(u + at, 4) | (uint64_t{LittleEndian(u + at + 4, 4)} << 32);
          at += 8;
        }
      }
      x += 4 + size;
    }
    entries.push_back(std::move(e));
    pos += 46 + name_len + extra_len + comment_len;
  }
  return entries;
}

std::string Inflate(std::string_view in, uint64_t size, const fs::path& path) {
  std::string out(size, '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) throw Error(path, "cannot initialise zlib");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int status = inflate(&z, Z_FINISH);
  const uint64_t produced = z.total_out;
  inflateEnd(&z);
  if (status != Z_STREAM_END || produced != size) {
    throw Error(path, std::string(kNpzEntry) + ": corrupt or truncated deflate data");
  }
  return out;
}

ClassScores ParseNpz(std::string_view zip, const fs::path& path, int expected_labels) {
  const std::vector<ZipEntry> entries = ZipDirectory(zip, path);
  const ZipEntry* entry = nullptr;
  for (const ZipEntry& e : entries) {
    if (e.name == kNpzEntry) entry = &e;
  }
  if (entry == nullptr && entries.size() == 1) entry = &entries.front();  // np.savez(f, array)
  if (entry == nullptr) {
    std::string names;
    for (const ZipEntry& e : entries) names += (names.empty() ? "" : ", ") + e.name;
    throw Error(path, "the .npz holds no array named 'scores' (it holds: " +
                          (names.empty() ? std::string("nothing") : names) + ")");
  }
  const std::string source = path.string() + " (" + entry->name + ")";
  const auto* u = reinterpret_cast<const unsigned char*>(zip.data());
  const uint64_t at = entry->local_offset;
  if (at + 30 > zip.size() || LittleEndian(u + at, 4) != 0x04034b50) {
    throw Error(source, "bad local zip header");
  }
  const uint64_t data = at + 30 + LittleEndian(u + at + 26, 2) + LittleEndian(u + at + 28, 2);
  if (data > zip.size() || zip.size() - data < entry->compressed) {
    throw Error(source, "truncated zip entry");
  }
  const std::string_view stored = zip.substr(data, entry->compressed);
  std::string inflated;
  std::string_view npy;
  if (entry->method == 0) {
    npy = stored;
  } else if (entry->method == 8) {
    // Bound the allocation by what deflate can reach (at most ~1032:1) and by zlib's 32-bit
    // buffer sizes before trusting the size.
    if (entry->uncompressed > 0xFFFFFFFFu || entry->uncompressed > 1100 * entry->compressed) {
      throw Error(source, "implausible uncompressed size " + std::to_string(entry->uncompressed));
    }
    inflated = Inflate(stored, entry->uncompressed, source);
    npy = inflated;
  } else {
    throw Error(source, "unsupported zip compression method " + std::to_string(entry->method) +
                            " (expected stored or deflate)");
  }
  if (npy.size() != entry->uncompressed ||
      crc32_z(0, reinterpret_cast<const Bytef*>(npy.data()), npy.size()) != entry->crc) {
    throw Error(source, "CRC mismatch: the archive is corrupt");
  }
  return ParseNpy(npy, source, expected_labels);
}

}  // namespace

void WriteClassScores(const fs::path& path, const ClassScores& scores, ScoresEncoding encoding) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".npy" && ext != ".npz") {
    throw Error(path, "class scores are written as .npy or .npz, not '" + ext + "'");
  }
  std::string bytes = NpyBytes(scores, encoding);
  if (ext == ".npz") bytes = NpzBytes(bytes, path);
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

ClassScores ReadClassScores(const fs::path& path, int expected_labels) {
  const std::string bytes = ReadFileBytes(path);
  if (bytes.starts_with(kZipLocalMagic) || bytes.starts_with("PK\x05\x06")) {
    return ParseNpz(bytes, path, expected_labels);
  }
  if (bytes.starts_with(std::string_view(kNpyMagic, kNpyMagicSize)) || bytes.size() < 10) {
    return ParseNpy(bytes, path.string(), expected_labels);
  }
  throw Error(path, "neither a NumPy .npy file nor a .npz archive (bad magic)");
}

cv::Mat ArgmaxLabels(const ClassScores& scores) {
  cv::Mat labels(scores.height, scores.width, CV_8UC1);
  for (int y = 0; y < scores.height; ++y) {
    auto* row = labels.ptr<uint8_t>(y);
    for (int x = 0; x < scores.width; ++x) {
      const auto p = scores.pixel(x, y);
      row[x] = static_cast<uint8_t>(std::max_element(p.begin(), p.end()) - p.begin());
    }
  }
  return labels;
}

}  // namespace semap
