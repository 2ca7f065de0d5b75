#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>

namespace mp::io {
namespace {

std::runtime_error ioError(const std::string& what, const std::string& path) {
    return std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

// path.tmp.<16 random hex digits>, created with O_EXCL so it is ours alone.
int createTemporary(const std::string& path, std::string& tmp) {
    std::random_device rd;
    static const char* hex = "0123456789abcdef";
    for (int attempt = 0; attempt < 100; ++attempt) {
        std::string suffix;
        for (int i = 0; i < 4; ++i) {
            uint32_t r = rd();
            for (int k = 0; k < 4; ++k, r >>= 4) suffix += hex[r & 15];
        }
        tmp = path + ".tmp." + suffix;
        const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0644);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    return -1;
}

class Fd {
public:
    explicit Fd(int fd) : fd_(fd) {}
    ~Fd() {
        if (fd_ >= 0) ::close(fd_);
    }
    int get() const { return fd_; }

private:
    int fd_;
};

}  // namespace

void writeFileAtomic(const std::string& path, const void* data, size_t size) {
    std::string tmp;
    int fd = createTemporary(path, tmp);
    if (fd < 0) throw ioError("cannot create a temporary file beside", path);
    const auto* p = static_cast<const char*>(data);
    size_t left = size;
    while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            auto err = ioError("cannot write", tmp);
            ::close(fd);
            ::unlink(tmp.c_str());
            throw err;
        }
        p += n;
        left -= static_cast<size_t>(n);
    }
    if (::fsync(fd) != 0 && errno != EINVAL && errno != ENOSYS) {
        auto err = ioError("cannot flush", tmp);
        ::close(fd);
        ::unlink(tmp.c_str());
        throw err;
    }
    ::close(fd);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        auto err = ioError("cannot rename temporary file onto", path);
        ::unlink(tmp.c_str());
        throw err;
    }
}

void writeFileAtomic(const std::string& path, const std::string& text) {
    writeFileAtomic(path, text.data(), text.size());
}

namespace {

std::vector<uint8_t> readUpTo(const std::string& path, uint64_t limit, bool refuseLonger) {
    Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0) throw ioError("cannot open", path);
    struct stat st{};
    if (::fstat(fd.get(), &st) != 0) throw ioError("cannot read", path);
    if (S_ISDIR(st.st_mode)) {
        errno = EISDIR;
        throw ioError("cannot read", path);
    }
    const auto tooLong = [&] {
        return std::runtime_error("cannot read '" + path + "': it is longer than the " + std::to_string(limit) +
                                  " bytes allowed");
    };
    std::vector<uint8_t> bytes;
    if (S_ISREG(st.st_mode)) {
        if (refuseLonger && uint64_t(st.st_size) > limit) throw tooLong();
        bytes.reserve(size_t(std::min<uint64_t>(uint64_t(st.st_size), limit)));
    }
    uint8_t buf[1 << 16];
    for (;;) {
        // One byte past the limit tells a longer file from one of exactly `limit`.
        const uint64_t left = limit - bytes.size();
        const uint64_t want = left >= sizeof buf ? sizeof buf : left + (refuseLonger ? 1 : 0);
        if (want == 0) break;
        const ssize_t n = ::read(fd.get(), buf, size_t(want));
        if (n < 0) {
            if (errno == EINTR) continue;
            throw ioError("cannot read", path);
        }
        if (n == 0) break;
        if (uint64_t(bytes.size()) + uint64_t(n) > limit) {
            if (refuseLonger) throw tooLong();
            bytes.insert(bytes.end(), buf, buf + (limit - bytes.size()));
            break;
        }
        bytes.insert(bytes.end(), buf, buf + n);
    }
    return bytes;
}

}  // namespace

std::vector<uint8_t> readFile(const std::string& path, uint64_t maxBytes) { return readUpTo(path, maxBytes, true); }

std::vector<uint8_t> readFilePrefix(const std::string& path, size_t n) { return readUpTo(path, n, false); }

}  // namespace mp::io
