// Internal plumbing shared by the image readers (no format spec of its own):
// the stored-sample types, a byte stream over a file's bytes that inflates
// zlib/gzip data on the fly (RFC 1950 / RFC 1952 via zlib), size limits that
// keep a lying header from causing a huge allocation, strict text parsing,
// and the conversion of stored samples to label or scalar images.
#pragma once

#include <mavr/image.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace mavr::image_io {

enum class SampleType { UInt8, Int8, UInt16, Int16, UInt32, Int32, UInt64, Int64, Float32, Float64 };

std::size_t sample_size(SampleType type);
std::string_view sample_name(SampleType type);
bool is_floating(SampleType type);

/// An image as a file stores it: placement plus the voxel bytes, in the
/// file's sample type and byte order (x fastest, then y, then z).
struct RawImage {
    std::array<std::int64_t, 3> dims{0, 0, 0};
    Vec3 spacing{1.0, 1.0, 1.0};
    Vec3 origin{0.0, 0.0, 0.0};
    Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();
    SampleType type = SampleType::UInt8;
    bool big_endian = false;
    double slope = 1.0;      ///< value = stored * slope + intercept (NIfTI scl_*)
    double intercept = 0.0;
    std::vector<std::uint8_t> bytes;
};

/// Largest voxel payload and voxel count a header may announce.
inline constexpr std::uint64_t kMaxVoxelBytes = std::uint64_t{1} << 34;
inline constexpr std::uint64_t kMaxVoxels = std::uint64_t{1} << 32;

/// Checks that every dimension is >= 1 and that the payload stays within the
/// limits; returns the payload size in bytes. `where` locates the header field.
std::uint64_t checked_payload_size(const std::string& what, const std::string& where,
                                   const std::array<std::int64_t, 3>& dims, std::size_t sample_bytes);

/// The whole file, or Error("<file>: cannot open ...").
std::vector<std::uint8_t> read_file(const std::filesystem::path& path);

/// True for the gzip magic 1f 8b.
bool has_gzip_magic(std::span<const std::uint8_t> bytes);

/// Sequential reader over bytes held in memory, either as they are or
/// inflated (zlib or gzip, detected from the stream header; concatenated
/// gzip members are read as one stream). Positions count decoded bytes; for
/// uncompressed data they start at `base` (the bytes' offset in their file).
class ByteStream {
public:
    ByteStream(std::span<const std::uint8_t> bytes, bool compressed, std::string what, std::uint64_t base = 0);
    ~ByteStream();
    ByteStream(const ByteStream&) = delete;
    ByteStream& operator=(const ByteStream&) = delete;

    /// Decodes up to n bytes to dst; returns how many (fewer only at the end
    /// of the data). Throws Error on corrupt compressed data.
    std::size_t read(std::uint8_t* dst, std::size_t n);
    /// Skips up to n bytes; returns how many were skipped.
    std::uint64_t skip(std::uint64_t n);
    std::uint64_t position() const { return position_; }
    bool compressed() const { return inflater_ != nullptr; }
    /// Bytes left; known only for uncompressed data.
    std::optional<std::uint64_t> remaining() const;
    /// For compressed data: the stream must reach its end marker (and pass its
    /// checksum) after the bytes read so far, up to a bounded amount of
    /// trailing decoded data. Throws Error for a truncated or corrupt stream.
    void check_end();

private:
    struct Inflater;
    std::span<const std::uint8_t> bytes_;
    std::string what_;
    std::uint64_t base_ = 0;
    std::uint64_t position_ = 0;
    std::unique_ptr<Inflater> inflater_;
};

/// Reads exactly `count` voxel bytes (allocating no more than the data really
/// holds) or throws "<file>: data ends at byte X, expected N bytes of voxels".
std::vector<std::uint8_t> read_voxel_bytes(ByteStream& stream, std::uint64_t count, const std::string& what);

/// Parses `count` whitespace- or comma-separated numbers into little-endian
/// Int64 (integral types) or Float64 samples; updates `type` accordingly.
std::vector<std::uint8_t> parse_ascii_samples(std::string_view text, std::uint64_t count, SampleType& type,
                                              bool& big_endian, const std::string& what);

/// Throws Error unless spacing is finite and > 0, origin finite and the
/// direction matrix finite and invertible.
void check_placement(const RawImage& image, const std::string& what);

LabelImage to_label_image(RawImage&& raw, const std::string& what);
ScalarImage to_scalar_image(RawImage&& raw, const std::string& what);

// The format readers (one file each).
RawImage read_inr(const std::filesystem::path& path);
RawImage read_nifti(const std::filesystem::path& path);
RawImage read_nrrd(const std::filesystem::path& path);
RawImage read_metaimage(const std::filesystem::path& path);

// Strict text helpers (no exceptions other than none: they return nullopt).
std::string_view trim(std::string_view s);
std::string to_lower(std::string_view s);
std::vector<std::string_view> split_words(std::string_view s);  ///< on whitespace
std::optional<std::int64_t> parse_int(std::string_view s);
std::optional<double> parse_double(std::string_view s);
/// The three positive integers of a header's dimensions field (`value`), or
/// what is wrong with it, naming the field as `field` ("DimSize", "'sizes'").
std::variant<std::array<std::int64_t, 3>, std::string> parse_three_sizes(std::string_view value, std::string_view field);
/// Printable excerpt of a possibly binary string for error messages.
std::string excerpt(std::string_view s);

/// A text line of a header, with its 1-based line number.
struct HeaderLine {
    int number = 0;
    std::string_view text;  ///< without the line terminator ("\n" or "\r\n")
    std::size_t next = 0;   ///< the offset of the byte after the terminator
};

/// Calls f(line) (a HeaderLine) for the lines of `text` in order, until f
/// returns false or the text ends.
template <class F> void for_each_header_line(std::string_view text, F&& f) {
    std::size_t pos = 0;
    for (int number = 1; pos < text.size(); ++number) {
        auto end = text.find('\n', pos);
        const bool last = end == std::string_view::npos;
        if (last) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        if (line.ends_with('\r')) line.remove_suffix(1);
        pos = last ? end : end + 1;
        if (!f(HeaderLine{number, line, pos})) return;
    }
}

}  // namespace mavr::image_io
