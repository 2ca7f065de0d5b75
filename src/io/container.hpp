#pragma once
// The one binary file format of the project: named n-dimensional arrays plus
// string key-value metadata, versioned and checksummed. Models, AAMs and
// corpora are all containers; their "kind" and "kind_version" metadata say
// which. See docs in README.md ("File formats") for the byte layout.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mp::io {

// The most a loader reads of one file (Container::load, readContainerFile).
constexpr uint64_t kMaxContainerBytes = uint64_t(256) << 20;

enum class DType : uint8_t { U8 = 1, I8 = 2, I16 = 3, I32 = 4, F32 = 5, F64 = 6 };
size_t dtypeSize(DType t);
const char* dtypeName(DType t);

// A file that is not a valid container (or not the kind expected): the
// message names the problem (truncated, bad checksum, wrong magic, ...).
struct FormatError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Array {
    DType dtype = DType::F32;
    std::vector<uint64_t> shape;
    std::vector<uint8_t> bytes;  // little-endian, row-major (C order)
    uint64_t count() const;
};

using MatrixRF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class Container {
public:
    static constexpr uint32_t kFormatVersion = 1;

    Container() = default;
    explicit Container(const std::string& kind, uint32_t kindVersion = 1);

    // Metadata.
    void setMeta(const std::string& key, const std::string& value) { meta_[key] = value; }
    bool hasMeta(const std::string& key) const { return meta_.count(key) != 0; }
    const std::string& meta(const std::string& key) const;  // throws FormatError if absent
    double metaNumber(const std::string& key) const;
    const std::map<std::string, std::string>& allMeta() const { return meta_; }

    // Checks "kind" and that "kind_version" is a version (1, 2, ...) not newer than this build reads.
    void requireKind(const std::string& kind, uint32_t maxVersion) const;

    // Arrays.
    void put(const std::string& name, Array a);
    void putMatrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXf>& m);
    void putVector(const std::string& name, const Eigen::Ref<const Eigen::VectorXf>& v);
    void putInts(const std::string& name, const std::vector<int32_t>& v, std::vector<uint64_t> shape = {});
    void putBytes(const std::string& name, const std::vector<uint8_t>& v);
    bool has(const std::string& name) const { return arrays_.count(name) != 0; }
    void erase(const std::string& name) { arrays_.erase(name); }
    void eraseMeta(const std::string& key) { meta_.erase(key); }
    const Array& array(const std::string& name) const;  // throws FormatError if absent
    const std::map<std::string, Array>& arrays() const { return arrays_; }

    // Typed reads; they check dtype and rank and throw FormatError naming the array.
    Eigen::MatrixXf matrix(const std::string& name) const;  // 2-D f32/f64
    Eigen::VectorXf vector(const std::string& name) const;  // 1-D f32/f64
    std::vector<int32_t> ints(const std::string& name) const;
    const std::vector<uint8_t>& bytes(const std::string& name) const;  // U8 or I8

    // Serialisation.
    std::vector<uint8_t> serialize() const;
    static Container parse(const uint8_t* data, size_t size);
    void save(const std::string& path) const;  // atomic
    // Reads at most kMaxContainerBytes of the file (see readContainerFile).
    static Container load(const std::string& path);

private:
    std::map<std::string, std::string> meta_;
    std::map<std::string, Array> arrays_;
};

// The bytes of a container file, refused (FormatError naming the path) as
// soon as its header shows it is not a container or declares a payload past
// `maxBytes`, or when the file is longer than that: a loader never reads
// more than `maxBytes` whatever the file is (/dev/zero included).
std::vector<uint8_t> readContainerFile(const std::string& path, uint64_t maxBytes = kMaxContainerBytes);

}  // namespace mp::io
