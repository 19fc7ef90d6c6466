// NRRD (Teem's "Definition of NRRD File Format", magics NRRD0001-NRRD0005):
// a text header of "<field>: <desc>" lines (and "<key>:=<value>" pairs,
// ignored) ended by a blank line, then the data (.nrrd), or a detached header
// (.nhdr) whose "data file" names the data. Supported: dimension 3, every
// scalar type, encodings raw, gzip and ascii, endian, sizes, spacings or
// space directions, space origin (the centre of the first sample), line skip
// and byte skip. The world space (e.g. left-posterior-superior) is kept as
// given.
#include "image/image_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <map>

namespace mavr::image_io {
namespace {

struct Field {
    std::string value;
    int line = 0;
};

struct Header {
    std::map<std::string, Field> fields;  ///< by lower-case field name
    std::size_t data_offset = 0;          ///< first byte after the header
};

/// Splits the header from the data; records every field with its line.
Header parse_header(std::span<const std::uint8_t> file, const std::string& what) {
    const std::string_view text(reinterpret_cast<const char*>(file.data()), file.size());
    Header header;
    header.data_offset = text.size();  // (a header without its blank line: no data)
    for_each_header_line(text, [&](const HeaderLine& l) {
        const std::string_view line = l.text;
        if (l.number == 1) {
            const bool ok = line.size() == 8 && line.starts_with("NRRD000") && line[7] >= '1' && line[7] <= '5';
            if (!ok)
                throw Error(fmt::format("{}: header line 1: not a NRRD file: expected magic 'NRRD000X', found {}",
                                        what, excerpt(line.substr(0, 16))));
            return true;
        }
        if (line.empty()) {  // the blank line that ends the header
            header.data_offset = l.next;
            return false;
        }
        if (line.front() == '#') return true;
        const auto colon = line.find(':');
        if (colon == std::string_view::npos || colon == 0)
            throw Error(fmt::format("{}: header line {}: expected '<field>: <value>', found {}", what, l.number,
                                    excerpt(line)));
        if (colon + 1 < line.size() && line[colon + 1] == '=') return true;  // key/value pair
        header.fields[to_lower(trim(line.substr(0, colon)))] = {std::string(trim(line.substr(colon + 1))), l.number};
        return true;
    });
    return header;
}

class FieldReader {
public:
    FieldReader(const Header& header, std::string what) : header_(header), what_(std::move(what)) {}

    const Field* find(std::string_view name, std::string_view alias = {}) const {
        if (auto it = header_.fields.find(std::string(name)); it != header_.fields.end()) return &it->second;
        if (alias.empty()) return nullptr;
        auto it = header_.fields.find(std::string(alias));
        return it == header_.fields.end() ? nullptr : &it->second;
    }
    const Field& require(std::string_view name) const {
        const Field* f = find(name);
        if (!f) throw Error(fmt::format("{}: header has no '{}' field", what_, name));
        return *f;
    }
    [[noreturn]] void fail(const Field& f, std::string_view message) const {
        throw Error(fmt::format("{}: header line {}: {}", what_, f.line, message));
    }
    const std::string& what() const { return what_; }

private:
    const Header& header_;
    std::string what_;
};

SampleType parse_type(const FieldReader& r) {
    const Field& f = r.require("type");
    std::string name;
    const std::string lower = to_lower(f.value);
    for (auto w : split_words(lower)) {
        if (!name.empty()) name += ' ';
        name += w;
    }
    static const std::map<std::string, SampleType, std::less<>> kTypes = {
        {"signed char", SampleType::Int8},       {"int8", SampleType::Int8},
        {"int8_t", SampleType::Int8},            {"uchar", SampleType::UInt8},
        {"unsigned char", SampleType::UInt8},    {"uint8", SampleType::UInt8},
        {"uint8_t", SampleType::UInt8},          {"short", SampleType::Int16},
        {"short int", SampleType::Int16},        {"signed short", SampleType::Int16},
        {"signed short int", SampleType::Int16}, {"int16", SampleType::Int16},
        {"int16_t", SampleType::Int16},          {"ushort", SampleType::UInt16},
        {"unsigned short", SampleType::UInt16},  {"unsigned short int", SampleType::UInt16},
        {"uint16", SampleType::UInt16},          {"uint16_t", SampleType::UInt16},
        {"int", SampleType::Int32},              {"signed int", SampleType::Int32},
        {"int32", SampleType::Int32},            {"int32_t", SampleType::Int32},
        {"uint", SampleType::UInt32},            {"unsigned int", SampleType::UInt32},
        {"uint32", SampleType::UInt32},          {"uint32_t", SampleType::UInt32},
        {"longlong", SampleType::Int64},         {"long long", SampleType::Int64},
        {"long long int", SampleType::Int64},    {"signed long long", SampleType::Int64},
        {"signed long long int", SampleType::Int64}, {"int64", SampleType::Int64},
        {"int64_t", SampleType::Int64},          {"ulonglong", SampleType::UInt64},
        {"unsigned long long", SampleType::UInt64}, {"unsigned long long int", SampleType::UInt64},
        {"uint64", SampleType::UInt64},          {"uint64_t", SampleType::UInt64},
        {"float", SampleType::Float32},          {"double", SampleType::Float64},
    };
    const auto it = kTypes.find(name);
    if (it == kTypes.end()) r.fail(f, fmt::format("unknown type {}", excerpt(f.value)));
    return it->second;
}

enum class Encoding { Raw, Gzip, Ascii };

Encoding parse_encoding(const FieldReader& r) {
    const Field& f = r.require("encoding");
    const std::string e = to_lower(f.value);
    if (e == "raw") return Encoding::Raw;
    if (e == "gzip" || e == "gz") return Encoding::Gzip;
    if (e == "ascii" || e == "text" || e == "txt") return Encoding::Ascii;
    r.fail(f, fmt::format("unknown encoding {} (supported: raw, gzip, ascii)", excerpt(f.value)));
}

std::vector<double> parse_numbers(const FieldReader& r, const Field& f, std::size_t count, std::string_view name) {
    const auto words = split_words(f.value);
    if (words.size() != count) r.fail(f, fmt::format("'{}' needs {} values, found {}", name, count, words.size()));
    std::vector<double> values;
    for (auto w : words) {
        const auto v = parse_double(w);
        if (!v) r.fail(f, fmt::format("'{}': {} is not a number", name, excerpt(w)));
        values.push_back(*v);
    }
    return values;
}

/// Parses "(x,y,z)" vectors separated by blanks; "none" gives nullopt.
std::vector<std::optional<Vec3>> parse_vectors(const FieldReader& r, const Field& f, std::string_view name) {
    std::vector<std::optional<Vec3>> vectors;
    std::string_view s = f.value;
    while (!(s = trim(s)).empty()) {
        if (s.starts_with("none")) {
            vectors.emplace_back();
            s.remove_prefix(4);
            continue;
        }
        const auto close = s.find(')');
        if (s.front() != '(' || close == std::string_view::npos)
            r.fail(f, fmt::format("'{}': expected '(x,y,z)' vectors, found {}", name, excerpt(s)));
        std::string_view inner = s.substr(1, close - 1);
        s.remove_prefix(close + 1);
        Vec3 v;
        for (int c = 0; c < 3; ++c) {
            const auto comma = inner.find(',');
            if ((c < 2) == (comma == std::string_view::npos))
                r.fail(f, fmt::format("'{}': each vector needs 3 components", name));
            const auto x = parse_double(inner.substr(0, comma));
            if (!x) r.fail(f, fmt::format("'{}': {} is not a number", name, excerpt(inner.substr(0, comma))));
            v[c] = *x;
            inner = comma == std::string_view::npos ? std::string_view{} : inner.substr(comma + 1);
        }
        vectors.emplace_back(v);
    }
    return vectors;
}

void check_space_dimension(const FieldReader& r) {
    if (const Field* f = r.find("space dimension")) {
        const auto d = parse_int(f->value);
        if (d != 3) r.fail(*f, fmt::format("space dimension {} is not supported (only 3)", excerpt(f->value)));
    }
    if (const Field* f = r.find("space")) {
        const std::string s = to_lower(f->value);
        if (s.ends_with("-time") || s == "rast" || s == "last" || s == "lpst")
            r.fail(*f, fmt::format("space {} has 4 dimensions; only 3D spaces are supported", excerpt(f->value)));
    }
}

void parse_placement(const FieldReader& r, RawImage& raw) {
    check_space_dimension(r);
    if (const Field* f = r.find("space directions")) {
        const auto dirs = parse_vectors(r, *f, "space directions");
        if (dirs.size() != 3) r.fail(*f, fmt::format("'space directions' needs 3 vectors, found {}", dirs.size()));
        for (int a = 0; a < 3; ++a) {
            if (!dirs[a]) r.fail(*f, "'space directions': every axis of a 3D image needs a vector, not 'none'");
            const double n = dirs[a]->norm();
            if (!std::isfinite(n) || n <= 0) r.fail(*f, fmt::format("'space directions': axis {} is zero", a));
            raw.spacing[a] = n;
            raw.direction.col(a) = *dirs[a] / n;
        }
    } else if (const Field* f = r.find("spacings")) {
        const auto s = parse_numbers(r, *f, 3, "spacings");
        for (int a = 0; a < 3; ++a) raw.spacing[a] = std::isnan(s[a]) ? 1.0 : s[a];
    }
    if (const Field* f = r.find("space origin")) {
        const auto o = parse_vectors(r, *f, "space origin");
        if (o.size() != 1 || !o[0]) r.fail(*f, "'space origin' needs one '(x,y,z)' vector");
        raw.origin = *o[0];
    }
}

std::array<std::int64_t, 3> parse_sizes(const FieldReader& r) {
    const Field& dim = r.require("dimension");
    if (parse_int(dim.value) != 3)
        r.fail(dim, fmt::format("dimension {} is not supported (only 3D scalar images)", excerpt(dim.value)));
    const Field& f = r.require("sizes");
    auto dims = parse_three_sizes(f.value, "'sizes'");
    if (const auto* problem = std::get_if<std::string>(&dims)) r.fail(f, *problem);
    return std::get<std::array<std::int64_t, 3>>(dims);
}

bool parse_endian(const FieldReader& r, SampleType type, Encoding encoding) {
    const Field* f = r.find("endian");
    if (!f) {
        if (sample_size(type) > 1 && encoding != Encoding::Ascii)
            throw Error(fmt::format("{}: header has no 'endian' field, needed for {} samples", r.what(),
                                    sample_name(type)));
        return false;
    }
    const std::string e = to_lower(f->value);
    if (e == "little") return false;
    if (e == "big") return true;
    r.fail(*f, fmt::format("unknown endian {} (expected little or big)", excerpt(f->value)));
}

std::int64_t parse_skip(const FieldReader& r, std::string_view name, std::string_view alias) {
    const Field* f = r.find(name, alias);
    if (!f) return 0;
    const auto v = parse_int(f->value);
    if (!v || *v < -1) r.fail(*f, fmt::format("'{}' must be an integer >= -1, found {}", name, excerpt(f->value)));
    return *v;
}

/// Where the data are: the file after its header, or a detached data file.
struct DataSource {
    std::vector<std::uint8_t> detached;   ///< the data file's bytes, if detached
    std::span<const std::uint8_t> whole;  ///< the file that holds the data
    std::size_t start = 0;                ///< first data byte in `whole`
    std::string what;                     ///< its name, for messages
};

void locate_data(const FieldReader& r, const std::filesystem::path& path, std::span<const std::uint8_t> file,
                 std::size_t data_offset, DataSource& source) {
    const Field* f = r.find("data file", "datafile");
    if (!f) {
        source.whole = file;
        source.start = data_offset;
        source.what = r.what();
        return;
    }
    const auto words = split_words(f->value);
    if (words.size() != 1 || words[0] == "LIST" || f->value.find('%') != std::string::npos)
        r.fail(*f, fmt::format("only a single detached data file is supported, found {}", excerpt(f->value)));
    std::filesystem::path data_path{std::string(words[0])};
    if (data_path.is_relative()) data_path = path.parent_path() / data_path;
    source.what = data_path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(data_path, ec))
        r.fail(*f, fmt::format("the data file {} does not exist", source.what));
    source.detached = read_file(data_path);
    source.whole = source.detached;
    source.start = 0;
}

/// Skips `lines` text lines at the start of the region.
std::span<const std::uint8_t> skip_lines(std::span<const std::uint8_t> region, std::int64_t lines,
                                         const std::string& what) {
    for (std::int64_t l = 0; l < lines; ++l) {
        const auto* nl = static_cast<const std::uint8_t*>(std::memchr(region.data(), '\n', region.size()));
        if (!nl) throw Error(fmt::format("{}: data ends before the {} lines of 'line skip'", what, lines));
        region = region.subspan(static_cast<std::size_t>(nl - region.data()) + 1);
    }
    return region;
}

}  // namespace

RawImage read_nrrd(const std::filesystem::path& path) {
    const std::string what = path.string();
    const auto file = read_file(path);
    const Header header = parse_header(file, what);
    const FieldReader r(header, what);

    RawImage raw;
    raw.dims = parse_sizes(r);
    raw.type = parse_type(r);
    const Encoding encoding = parse_encoding(r);
    raw.big_endian = parse_endian(r, raw.type, encoding);
    parse_placement(r, raw);
    const auto size = checked_payload_size(what, "header", raw.dims, sample_size(raw.type));
    const auto line_skip = parse_skip(r, "line skip", "lineskip");
    const auto byte_skip = parse_skip(r, "byte skip", "byteskip");
    if (line_skip < 0) r.fail(*r.find("line skip", "lineskip"), "'line skip' must not be negative");

    DataSource source;
    locate_data(r, path, file, header.data_offset, source);
    const std::string& data_what = source.what;
    auto region = skip_lines(source.whole.subspan(source.start), line_skip, data_what);

    if (encoding == Encoding::Ascii) {
        if (byte_skip < 0) throw Error(fmt::format("{}: 'byte skip: -1' needs raw encoding", what));
        region = region.subspan(std::min<std::size_t>(region.size(), static_cast<std::size_t>(byte_skip)));
        const std::string_view text(reinterpret_cast<const char*>(region.data()), region.size());
        const auto voxels = size / sample_size(raw.type);
        raw.bytes = parse_ascii_samples(text, voxels, raw.type, raw.big_endian, data_what);
        return raw;
    }
    if (encoding == Encoding::Raw && byte_skip == -1) {  // the data are the file's last bytes
        if (region.size() < size)
            throw Error(fmt::format("{}: data ends at byte {}, expected {} bytes of voxels", data_what,
                                    source.whole.size(), size));
        region = region.subspan(region.size() - size);
    }
    if (encoding == Encoding::Gzip && byte_skip < 0)
        throw Error(fmt::format("{}: 'byte skip: -1' needs raw encoding", what));
    const auto base = static_cast<std::uint64_t>(region.data() - source.whole.data());
    ByteStream stream(region, encoding == Encoding::Gzip, data_what, base);
    const auto skip = static_cast<std::uint64_t>(std::max<std::int64_t>(byte_skip, 0));
    if (stream.skip(skip) != skip)
        throw Error(fmt::format("{}: data ends before the {} bytes of 'byte skip'", data_what, skip));
    raw.bytes = read_voxel_bytes(stream, size, data_what);
    return raw;
}

}  // namespace mavr::image_io
