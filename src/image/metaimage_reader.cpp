// MetaImage (ITK/VTK MetaIO, .mha with the data after the header, .mhd with
// a separate data file): "Key = Value" text lines ending with ElementDataFile
// (LOCAL or a file name). Keys read: ObjectType, NDims (3), DimSize,
// ElementSpacing (else ElementSize), Offset (alias Position, Origin),
// TransformMatrix (alias Rotation, Orientation: the axis vectors one after
// the other), ElementType MET_CHAR..MET_DOUBLE, ElementNumberOfChannels (1),
// BinaryData, BinaryDataByteOrderMSB (alias ElementByteOrderMSB),
// CompressedData (zlib), CompressedDataSize, HeaderSize.
#include "image/image_io.hpp"

#include <fmt/format.h>

#include <map>

namespace mavr::image_io {
namespace {

struct Entry {
    std::string value;
    int line = 0;
};

struct Header {
    std::map<std::string, Entry> entries;  ///< by lower-case key
    std::size_t data_offset = 0;           ///< after the ElementDataFile line
};

Header parse_header(std::span<const std::uint8_t> file, const std::string& what) {
    const std::string_view text(reinterpret_cast<const char*>(file.data()), file.size());
    Header header;
    for_each_header_line(text, [&](const HeaderLine& l) {
        const std::string_view line = trim(l.text);
        if (line.empty() || line.front() == '#') return true;
        const auto eq = line.find('=');
        if (eq == std::string_view::npos || eq == 0)
            throw Error(fmt::format("{}: header line {}: expected 'Key = Value', found {}", what, l.number,
                                    excerpt(line)));
        const std::string key = to_lower(trim(line.substr(0, eq)));
        if (header.entries.empty() && key != "objecttype" && key != "ndims")
            throw Error(fmt::format("{}: header line {}: not a MetaImage header: expected ObjectType or NDims, "
                                    "found {}",
                                    what, l.number, excerpt(line.substr(0, eq))));
        header.entries[key] = {std::string(trim(line.substr(eq + 1))), l.number};
        if (key != "elementdatafile") return true;
        header.data_offset = l.next;  // (after a line: never 0)
        return false;
    });
    if (header.data_offset == 0) throw Error(fmt::format("{}: header has no ElementDataFile line", what));
    return header;
}

class EntryReader {
public:
    EntryReader(const Header& header, std::string what) : header_(header), what_(std::move(what)) {}
    const Entry* find(std::initializer_list<std::string_view> names) const {
        for (auto n : names)
            if (auto it = header_.entries.find(std::string(n)); it != header_.entries.end()) return &it->second;
        return nullptr;
    }
    const Entry& require(std::string_view name, std::string_view display) const {
        const Entry* e = find({name});
        if (!e) throw Error(fmt::format("{}: header has no {}", what_, display));
        return *e;
    }
    [[noreturn]] void fail(const Entry& e, std::string_view message) const {
        throw Error(fmt::format("{}: header line {}: {}", what_, e.line, message));
    }
    bool boolean(const Entry* e, bool fallback) const {
        if (!e) return fallback;
        const std::string v = to_lower(e->value);
        if (v == "true" || v == "1") return true;
        if (v == "false" || v == "0") return false;
        fail(*e, fmt::format("expected True or False, found {}", excerpt(e->value)));
    }
    std::vector<double> numbers(const Entry& e, std::size_t count) const {
        const auto words = split_words(e.value);
        if (words.size() != count) fail(e, fmt::format("expected {} numbers, found {}", count, words.size()));
        std::vector<double> values;
        for (auto w : words) {
            const auto v = parse_double(w);
            if (!v) fail(e, fmt::format("{} is not a number", excerpt(w)));
            values.push_back(*v);
        }
        return values;
    }
    const std::string& what() const { return what_; }

private:
    const Header& header_;
    std::string what_;
};

SampleType parse_element_type(const EntryReader& r) {
    const Entry& e = r.require("elementtype", "ElementType");
    static const std::map<std::string, SampleType, std::less<>> kTypes = {
        {"MET_CHAR", SampleType::Int8},      {"MET_UCHAR", SampleType::UInt8},
        {"MET_SHORT", SampleType::Int16},    {"MET_USHORT", SampleType::UInt16},
        {"MET_INT", SampleType::Int32},      {"MET_UINT", SampleType::UInt32},
        {"MET_LONG", SampleType::Int32},     {"MET_ULONG", SampleType::UInt32},
        {"MET_LONG_LONG", SampleType::Int64}, {"MET_ULONG_LONG", SampleType::UInt64},
        {"MET_FLOAT", SampleType::Float32},  {"MET_DOUBLE", SampleType::Float64},
    };
    const auto it = kTypes.find(e.value);
    if (it == kTypes.end()) r.fail(e, fmt::format("unsupported ElementType {}", excerpt(e.value)));
    return it->second;
}

std::array<std::int64_t, 3> parse_dims(const EntryReader& r) {
    const Entry& nd = r.require("ndims", "NDims");
    if (parse_int(nd.value) != 3) r.fail(nd, fmt::format("NDims {} is not supported (only 3)", excerpt(nd.value)));
    const Entry& e = r.require("dimsize", "DimSize");
    auto dims = parse_three_sizes(e.value, "DimSize");
    if (const auto* problem = std::get_if<std::string>(&dims)) r.fail(e, *problem);
    return std::get<std::array<std::int64_t, 3>>(dims);
}

void parse_placement(const EntryReader& r, RawImage& raw) {
    if (const Entry* e = r.find({"elementspacing", "elementsize"})) {
        const auto s = r.numbers(*e, 3);
        raw.spacing = Vec3(s[0], s[1], s[2]);
    }
    if (const Entry* e = r.find({"offset", "position", "origin"})) {
        const auto o = r.numbers(*e, 3);
        raw.origin = Vec3(o[0], o[1], o[2]);
    }
    if (const Entry* e = r.find({"transformmatrix", "rotation", "orientation"})) {
        const auto m = r.numbers(*e, 9);
        for (int axis = 0; axis < 3; ++axis)
            for (int c = 0; c < 3; ++c) raw.direction(c, axis) = m[3 * axis + c];
    }
}

void check_object(const EntryReader& r) {
    if (const Entry* e = r.find({"objecttype"}); e && to_lower(e->value) != "image")
        r.fail(*e, fmt::format("ObjectType {} is not an image", excerpt(e->value)));
    if (const Entry* e = r.find({"elementnumberofchannels"}); e && parse_int(e->value) != 1)
        r.fail(*e, fmt::format("ElementNumberOfChannels {}: only scalar images are supported", excerpt(e->value)));
}

}  // namespace

RawImage read_metaimage(const std::filesystem::path& path) {
    const std::string what = path.string();
    const auto file = read_file(path);
    const Header header = parse_header(file, what);
    const EntryReader r(header, what);
    check_object(r);

    RawImage raw;
    raw.dims = parse_dims(r);
    raw.type = parse_element_type(r);
    raw.big_endian = r.boolean(r.find({"binarydatabyteordermsb", "elementbyteordermsb"}), false);
    parse_placement(r, raw);
    const bool compressed = r.boolean(r.find({"compresseddata"}), false);
    const bool binary = r.boolean(r.find({"binarydata"}), true);
    const auto size = checked_payload_size(what, "header", raw.dims, sample_size(raw.type));

    // Where the data are.
    const Entry& data_file = r.require("elementdatafile", "ElementDataFile");
    std::vector<std::uint8_t> detached;
    std::span<const std::uint8_t> region;
    std::string data_what = what;
    std::uint64_t base = 0;
    if (data_file.value == "LOCAL") {
        base = header.data_offset;
        region = std::span(file).subspan(header.data_offset);
    } else {
        const auto words = split_words(data_file.value);
        if (words.size() != 1 || words[0] == "LIST" || data_file.value.find('%') != std::string::npos)
            r.fail(data_file, fmt::format("only LOCAL or a single data file is supported, found {}",
                                          excerpt(data_file.value)));
        std::filesystem::path data_path(data_file.value);
        if (data_path.is_relative()) data_path = path.parent_path() / data_path;
        data_what = data_path.string();
        std::error_code ec;
        if (!std::filesystem::is_regular_file(data_path, ec))
            r.fail(data_file, fmt::format("the data file {} does not exist", data_what));
        detached = read_file(data_path);
        region = detached;
        if (const Entry* e = r.find({"headersize"})) {
            const auto skip = parse_int(e->value);
            if (!skip || *skip < -1) r.fail(*e, fmt::format("HeaderSize {} is invalid", excerpt(e->value)));
            if (*skip == -1) {  // the data are the file's last bytes
                if (compressed || !binary) r.fail(*e, "HeaderSize -1 needs uncompressed binary data");
                if (region.size() < size)
                    throw Error(fmt::format("{}: data ends at byte {}, expected {} bytes of voxels", data_what,
                                            region.size(), size));
                base = region.size() - size;
            } else {
                base = std::min<std::uint64_t>(static_cast<std::uint64_t>(*skip), region.size());
            }
            region = region.subspan(static_cast<std::size_t>(base));
        }
    }
    if (const Entry* e = r.find({"compresseddatasize"}); e && compressed) {
        const auto n = parse_int(e->value);
        if (!n || *n < 0) r.fail(*e, fmt::format("CompressedDataSize {} is invalid", excerpt(e->value)));
        if (static_cast<std::uint64_t>(*n) < region.size()) region = region.first(static_cast<std::size_t>(*n));
    }
    if (!binary) {
        const std::string_view text(reinterpret_cast<const char*>(region.data()), region.size());
        raw.bytes = parse_ascii_samples(text, size / sample_size(raw.type), raw.type, raw.big_endian, data_what);
        return raw;
    }
    ByteStream stream(region, compressed, data_what, base);
    raw.bytes = read_voxel_bytes(stream, size, data_what);
    return raw;
}

}  // namespace mavr::image_io
