// Shared plumbing of the image readers: zlib/gzip streams (RFC 1950/1952
// through zlib's inflate), size limits, ASCII samples, sample conversion.
#include "image/image_io.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>
#include <type_traits>
#include <utility>

namespace mavr::image_io {

// ---------------------------------------------------------------- samples

std::size_t sample_size(SampleType type) {
    switch (type) {
        case SampleType::UInt8:
        case SampleType::Int8: return 1;
        case SampleType::UInt16:
        case SampleType::Int16: return 2;
        case SampleType::UInt32:
        case SampleType::Int32:
        case SampleType::Float32: return 4;
        case SampleType::UInt64:
        case SampleType::Int64:
        case SampleType::Float64: return 8;
    }
    return 1;
}

std::string_view sample_name(SampleType type) {
    switch (type) {
        case SampleType::UInt8: return "uint8";
        case SampleType::Int8: return "int8";
        case SampleType::UInt16: return "uint16";
        case SampleType::Int16: return "int16";
        case SampleType::UInt32: return "uint32";
        case SampleType::Int32: return "int32";
        case SampleType::UInt64: return "uint64";
        case SampleType::Int64: return "int64";
        case SampleType::Float32: return "float32";
        case SampleType::Float64: return "float64";
    }
    return "?";
}

bool is_floating(SampleType type) { return type == SampleType::Float32 || type == SampleType::Float64; }

std::uint64_t checked_payload_size(const std::string& what, const std::string& where,
                                   const std::array<std::int64_t, 3>& dims, std::size_t sample_bytes) {
    for (int a = 0; a < 3; ++a)
        if (dims[a] < 1)
            throw Error(fmt::format("{}: {}: image size {} along axis {} must be at least 1", what, where,
                                    dims[a], "xyz"[a]));
    std::uint64_t voxels = 1;
    for (auto d : dims) {
        if (static_cast<std::uint64_t>(d) > kMaxVoxels / voxels)  // voxels * d > kMaxVoxels, without overflow
            throw Error(fmt::format("{}: {}: image of {}x{}x{} voxels exceeds the limit of 2^32 voxels", what,
                                    where, dims[0], dims[1], dims[2]));
        voxels *= static_cast<std::uint64_t>(d);
    }
    const std::uint64_t bytes = voxels * sample_bytes;
    if (bytes > kMaxVoxelBytes)
        throw Error(fmt::format("{}: {}: image of {}x{}x{} voxels of {} bytes ({} bytes) exceeds the limit of "
                                "2^34 bytes",
                                what, where, dims[0], dims[1], dims[2], sample_bytes, bytes));
    return bytes;
}

// ---------------------------------------------------------------- files

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error(fmt::format("{}: cannot open: no such file", path.string()));
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw Error(fmt::format("{}: cannot open: {}", path.string(), ec.message()));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt::format("{}: cannot open for reading", path.string()));
    std::vector<std::uint8_t> bytes(size);
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
    if (static_cast<std::uintmax_t>(in.gcount()) != size)
        throw Error(fmt::format("{}: read error after {} of {} bytes", path.string(), in.gcount(), size));
    return bytes;
}

bool has_gzip_magic(std::span<const std::uint8_t> bytes) {
    return bytes.size() >= 2 && bytes[0] == 0x1f && bytes[1] == 0x8b;
}

// ---------------------------------------------------------------- ByteStream

struct ByteStream::Inflater {
    z_stream z{};
    bool finished = false;  ///< reached the end of the last member
    std::size_t consumed = 0;  ///< compressed bytes handed to zlib so far
};

ByteStream::ByteStream(std::span<const std::uint8_t> bytes, bool compressed, std::string what,
                       std::uint64_t base)
    : bytes_(bytes), what_(std::move(what)) {
    if (!compressed) {
        base_ = position_ = base;
        return;
    }
    inflater_ = std::make_unique<Inflater>();
    if (inflateInit2(&inflater_->z, 15 + 32) != Z_OK)  // 15 + 32: detect zlib or gzip
        throw Error(fmt::format("{}: cannot initialise zlib", what_));
}

ByteStream::~ByteStream() {
    if (inflater_) inflateEnd(&inflater_->z);
}

std::optional<std::uint64_t> ByteStream::remaining() const {
    if (inflater_) return std::nullopt;
    return bytes_.size() - (position_ - base_);
}

std::size_t ByteStream::read(std::uint8_t* dst, std::size_t n) {
    if (!inflater_) {
        const std::uint64_t at = position_ - base_;
        const auto take = static_cast<std::size_t>(std::min<std::uint64_t>(n, bytes_.size() - at));
        if (take > 0) std::memcpy(dst, bytes_.data() + at, take);
        position_ += take;
        return take;
    }
    Inflater& in = *inflater_;
    std::size_t produced = 0;
    constexpr std::size_t kChunk = std::size_t{1} << 30;  // zlib counts in 32-bit uInt
    while (produced < n && !in.finished) {
        if (in.z.avail_in == 0) {
            const std::size_t left = bytes_.size() - in.consumed;
            if (left == 0) break;  // truncated stream: the caller reports the short read
            in.z.next_in = const_cast<Bytef*>(bytes_.data() + in.consumed);
            in.z.avail_in = static_cast<uInt>(std::min(left, kChunk));
            in.consumed += in.z.avail_in;
        }
        const std::size_t want = std::min(n - produced, kChunk);
        in.z.next_out = dst + produced;
        in.z.avail_out = static_cast<uInt>(want);
        const int rc = inflate(&in.z, Z_NO_FLUSH);
        produced += want - in.z.avail_out;
        if (rc == Z_STREAM_END) {
            // Another gzip member may follow (concatenated .gz files).
            const std::size_t at = in.consumed - in.z.avail_in;
            if (has_gzip_magic(bytes_.subspan(at))) {
                inflateReset(&in.z);
            } else {
                in.finished = true;
            }
        } else if (rc == Z_BUF_ERROR) {
            // No progress: either more input is needed (refilled above) or the
            // stream is truncated.
            if (in.z.avail_in != 0 || in.consumed == bytes_.size()) break;
        } else if (rc != Z_OK) {
            const std::size_t at = in.consumed - in.z.avail_in;
            throw Error(fmt::format("{}: corrupt compressed data near compressed byte {} (decoded byte {}): {}",
                                    what_, at, position_ + produced, in.z.msg ? in.z.msg : "zlib error"));
        }
    }
    position_ += produced;
    return produced;
}

std::uint64_t ByteStream::skip(std::uint64_t n) {
    std::vector<std::uint8_t> scratch(static_cast<std::size_t>(std::min<std::uint64_t>(n, 1 << 16)));
    std::uint64_t done = 0;
    while (done < n) {
        const auto want = static_cast<std::size_t>(std::min<std::uint64_t>(n - done, scratch.size()));
        const auto got = read(scratch.data(), want);
        done += got;
        if (got < want) break;
    }
    return done;
}

void ByteStream::check_end() {
    if (!inflater_) return;
    constexpr std::uint64_t kMaxTrailing = std::uint64_t{1} << 24;
    std::uint8_t scratch[4096];
    std::uint64_t trailing = 0;
    while (!inflater_->finished && trailing < kMaxTrailing) {
        const auto got = read(scratch, sizeof scratch);
        trailing += got;
        if (got == 0) break;
    }
    if (!inflater_->finished && trailing < kMaxTrailing)
        throw Error(fmt::format("{}: compressed data is truncated: the stream ends without its end marker "
                                "after {} decoded bytes",
                                what_, position_));
}

std::vector<std::uint8_t> read_voxel_bytes(ByteStream& stream, std::uint64_t count, const std::string& what) {
    const std::uint64_t start = stream.position();
    auto truncated = [&](std::uint64_t end) {
        return Error(fmt::format("{}: data ends at byte {}, expected {} bytes of voxels from byte {}", what, end,
                                 count, start));
    };
    if (auto left = stream.remaining(); left && *left < count) throw truncated(start + *left);

    // Compressed data of unknown size: grow geometrically from 1 MiB so that
    // a truncated stream never makes us allocate what its header merely claims.
    std::vector<std::uint8_t> bytes;
    if (!stream.compressed()) bytes.reserve(static_cast<std::size_t>(count));
    constexpr std::uint64_t kFirstChunk = std::uint64_t{1} << 20;
    while (bytes.size() < count) {
        const std::size_t have = bytes.size();
        const std::uint64_t chunk = stream.compressed() ? std::max<std::uint64_t>(kFirstChunk, have) : count;
        const auto want = static_cast<std::size_t>(std::min<std::uint64_t>(count - have, chunk));
        bytes.resize(have + want);
        const std::size_t got = stream.read(bytes.data() + have, want);
        if (got < want) throw truncated(start + have + got);
    }
    stream.check_end();
    return bytes;
}

// ---------------------------------------------------------------- ASCII samples

std::vector<std::uint8_t> parse_ascii_samples(std::string_view text, std::uint64_t count, SampleType& type,
                                              bool& big_endian, const std::string& what) {
    const bool floating = is_floating(type);
    if (count > text.size() / 2 + 1)  // every value needs a digit and a separator
        throw Error(fmt::format("{}: ascii data of {} bytes cannot hold {} values", what, text.size(), count));
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(count) * 8);
    std::size_t pos = 0;
    auto is_sep = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ',' || c == '\f' || c == '\v'; };
    for (std::uint64_t v = 0; v < count; ++v) {
        while (pos < text.size() && is_sep(text[pos])) ++pos;
        if (pos == text.size())
            throw Error(fmt::format("{}: ascii data ends after {} values, expected {}", what, v, count));
        std::size_t end = pos;
        while (end < text.size() && !is_sep(text[end])) ++end;
        const auto word = text.substr(pos, end - pos);
        if (floating) {
            const auto value = parse_double(word);
            if (!value) throw Error(fmt::format("{}: ascii value {} is not a number: {}", what, v, excerpt(word)));
            std::memcpy(bytes.data() + v * 8, &*value, 8);
        } else {
            const auto value = parse_int(word);
            if (!value)
                throw Error(fmt::format("{}: ascii value {} is not an integer: {}", what, v, excerpt(word)));
            std::memcpy(bytes.data() + v * 8, &*value, 8);
        }
        pos = end;
    }
    type = floating ? SampleType::Float64 : SampleType::Int64;
    big_endian = std::endian::native == std::endian::big;
    return bytes;
}

// ---------------------------------------------------------------- placement

void check_placement(const RawImage& image, const std::string& what) {
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(image.spacing[a]) || image.spacing[a] <= 0)
            throw Error(fmt::format("{}: voxel spacing {} along axis {} must be positive", what, image.spacing[a],
                                    "xyz"[a]));
    if (!image.origin.allFinite()) throw Error(fmt::format("{}: the image origin is not finite", what));
    if (!image.direction.allFinite()) throw Error(fmt::format("{}: the direction matrix is not finite", what));
    if (std::abs(image.direction.determinant()) < 1e-6)
        throw Error(fmt::format("{}: the direction matrix is singular (its axes are not independent)", what));
}

// ---------------------------------------------------------------- conversion

namespace {

template <class T>
T load_sample(const std::uint8_t* p, bool swap) {
    if constexpr (sizeof(T) == 1) {
        T v;
        std::memcpy(&v, p, 1);
        return v;
    } else {
        using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                     std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
        U u;
        std::memcpy(&u, p, sizeof u);
        if (swap) {
            if constexpr (sizeof(T) == 2) u = __builtin_bswap16(u);
            else if constexpr (sizeof(T) == 4) u = __builtin_bswap32(u);
            else u = __builtin_bswap64(u);
        }
        return std::bit_cast<T>(u);
    }
}

std::string voxel_name(const RawImage& raw, std::size_t n) {
    const auto nx = static_cast<std::size_t>(raw.dims[0]);
    const auto ny = static_cast<std::size_t>(raw.dims[1]);
    return fmt::format("voxel ({},{},{})", n % nx, (n / nx) % ny, n / (nx * ny));
}

bool needs_scaling(const RawImage& raw) { return !(raw.slope == 1.0 && raw.intercept == 0.0); }

template <class T>
void convert_labels(const RawImage& raw, std::vector<Label>& out, const std::string& what) {
    const bool swap = raw.big_endian != (std::endian::native == std::endian::big);
    const std::uint8_t* p = raw.bytes.data();
    constexpr double kMin = std::numeric_limits<Label>::min();
    constexpr double kMax = std::numeric_limits<Label>::max();
    const bool scaled = needs_scaling(raw);
    for (std::size_t n = 0; n < out.size(); ++n, p += sizeof(T)) {
        const T v = load_sample<T>(p, swap);
        if constexpr (std::is_integral_v<T>) {
            if (!scaled) {
                if (std::in_range<Label>(v)) {
                    out[n] = static_cast<Label>(v);
                    continue;
                }
                throw Error(fmt::format("{}: {} has value {}, which does not fit a 32-bit label", what,
                                        voxel_name(raw, n), v));
            }
        }
        const double x = static_cast<double>(v) * raw.slope + raw.intercept;
        if (!std::isfinite(x) || x != std::floor(x))
            throw Error(fmt::format("{}: {} has value {}, not an integer label", what, voxel_name(raw, n), x));
        if (x < kMin || x > kMax)
            throw Error(fmt::format("{}: {} has value {}, which does not fit a 32-bit label", what,
                                    voxel_name(raw, n), x));
        out[n] = static_cast<Label>(x);
    }
}

template <class T>
void convert_scalars(const RawImage& raw, std::vector<float>& out) {
    const bool swap = raw.big_endian != (std::endian::native == std::endian::big);
    const std::uint8_t* p = raw.bytes.data();
    const bool scaled = needs_scaling(raw);
    for (std::size_t n = 0; n < out.size(); ++n, p += sizeof(T)) {
        const T v = load_sample<T>(p, swap);
        out[n] = scaled ? static_cast<float>(static_cast<double>(v) * raw.slope + raw.intercept)
                        : static_cast<float>(v);
    }
}

template <class F>
void dispatch_type(SampleType type, F&& f) {
    switch (type) {
        case SampleType::UInt8: return f(std::uint8_t{});
        case SampleType::Int8: return f(std::int8_t{});
        case SampleType::UInt16: return f(std::uint16_t{});
        case SampleType::Int16: return f(std::int16_t{});
        case SampleType::UInt32: return f(std::uint32_t{});
        case SampleType::Int32: return f(std::int32_t{});
        case SampleType::UInt64: return f(std::uint64_t{});
        case SampleType::Int64: return f(std::int64_t{});
        case SampleType::Float32: return f(float{});
        case SampleType::Float64: return f(double{});
    }
}

template <class T>
Image<T> placed_image(const RawImage& raw, const std::string& what) {
    check_placement(raw, what);
    const std::uint64_t voxels = static_cast<std::uint64_t>(raw.dims[0]) * static_cast<std::uint64_t>(raw.dims[1]) *
                                 static_cast<std::uint64_t>(raw.dims[2]);
    if (raw.bytes.size() != voxels * sample_size(raw.type))
        throw Error(fmt::format("{}: internal error: {} voxel bytes for {} voxels", what, raw.bytes.size(), voxels));
    Image<T> image;
    image.dims = raw.dims;
    image.spacing = raw.spacing;
    image.origin = raw.origin;
    image.direction = raw.direction;
    image.values.resize(static_cast<std::size_t>(voxels));
    return image;
}

}  // namespace

LabelImage to_label_image(RawImage&& raw, const std::string& what) {
    if (!std::isfinite(raw.slope) || !std::isfinite(raw.intercept))
        throw Error(fmt::format("{}: the intensity scaling is not finite", what));
    LabelImage image = placed_image<Label>(raw, what);
    dispatch_type(raw.type, [&](auto tag) { convert_labels<decltype(tag)>(raw, image.values, what); });
    raw.bytes = {};
    return image;
}

ScalarImage to_scalar_image(RawImage&& raw, const std::string& what) {
    if (!std::isfinite(raw.slope) || !std::isfinite(raw.intercept))
        throw Error(fmt::format("{}: the intensity scaling is not finite", what));
    ScalarImage image = placed_image<float>(raw, what);
    dispatch_type(raw.type, [&](auto tag) { convert_scalars<decltype(tag)>(raw, image.values); });
    raw.bytes = {};
    return image;
}

// ---------------------------------------------------------------- text

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t\r\n\f\v");
    if (first == std::string_view::npos) return {};
    const auto last = s.find_last_not_of(" \t\r\n\f\v");
    return s.substr(first, last - first + 1);
}

std::string to_lower(std::string_view s) {
    std::string out(s);
    for (auto& c : out)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    return out;
}

std::vector<std::string_view> split_words(std::string_view s) {
    std::vector<std::string_view> words;
    std::size_t pos = 0;
    while (true) {
        pos = s.find_first_not_of(" \t\r\n\f\v", pos);
        if (pos == std::string_view::npos) break;
        auto end = s.find_first_of(" \t\r\n\f\v", pos);
        if (end == std::string_view::npos) end = s.size();
        words.push_back(s.substr(pos, end - pos));
        pos = end;
    }
    return words;
}

std::optional<std::int64_t> parse_int(std::string_view s) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    std::int64_t v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || ptr != s.data() + s.size() || s.empty()) return std::nullopt;
    return v;
}

std::variant<std::array<std::int64_t, 3>, std::string> parse_three_sizes(std::string_view value, std::string_view field) {
    const auto words = split_words(value);
    if (words.size() != 3) return fmt::format("{} needs 3 values, found {}", field, words.size());
    std::array<std::int64_t, 3> dims{};
    for (int a = 0; a < 3; ++a) {
        const auto v = parse_int(words[a]);
        if (!v || *v < 1) return fmt::format("{}: {} is not a positive integer", field, excerpt(words[a]));
        dims[a] = *v;
    }
    return dims;
}

std::optional<double> parse_double(std::string_view s) {
    s = trim(s);
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || ptr != s.data() + s.size() || s.empty()) return std::nullopt;
    return v;
}

std::string excerpt(std::string_view s) {
    constexpr std::size_t kMax = 60;
    std::string out = "'";
    for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
        else out += fmt::format("\\x{:02x}", c);
    }
    if (s.size() > kMax) out += "...";
    return out + "'";
}

}  // namespace mavr::image_io
