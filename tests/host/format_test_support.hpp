// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared helpers of the recording-format tests (tests/host/*_test.cpp).

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"

namespace batdeck_test {

/// Every frame of a reader and its final error.
struct ReadResult {
    std::vector<batdeck::host::Frame> frames;
    std::optional<batdeck::host::ParseError> error;
};

template <class Reader>
ReadResult drain(Reader& reader) {
    ReadResult r;
    batdeck::host::Frame f;
    while (reader.next(f)) { r.frames.push_back(f); }
    // the error is sticky and next() stays false
    EXPECT_FALSE(reader.next(f));
    r.error = reader.error();
    return r;
}

/// Asserts the error's position, kind and reason (and its message's shape).
inline void expect_error(const ReadResult& r, std::size_t line, std::size_t column,
                         batdeck::host::ParseErrorKind kind, const std::string& reason) {
    ASSERT_TRUE(r.error.has_value()) << "expected an error: " << reason;
    EXPECT_EQ(r.error->line, line) << r.error->message();
    EXPECT_EQ(r.error->column, column) << r.error->message();
    EXPECT_EQ(r.error->kind, kind) << r.error->message();
    EXPECT_EQ(r.error->reason, reason);
    EXPECT_EQ(r.error->message(), r.error->file + ":" + std::to_string(line) + ":" +
                                      std::to_string(column) + ": " + reason);
}

/// An input stream that produces `lines` lines on demand (line k from `make(k)`) and never
/// holds more than one of them: a file of any size in constant memory.
class GeneratedStreambuf : public std::streambuf {
public:
    GeneratedStreambuf(std::size_t lines, std::function<std::string(std::size_t)> make)
        : lines_(lines), make_(std::move(make)) {}

    [[nodiscard]] std::size_t bytes_produced() const { return bytes_; }
    [[nodiscard]] std::size_t largest_chunk() const { return largest_; }

protected:
    int_type underflow() override {
        if (gptr() != egptr()) { return traits_type::to_int_type(*gptr()); }
        if (next_ == lines_) { return traits_type::eof(); }
        current_ = make_(next_++);
        bytes_ += current_.size();
        if (current_.size() > largest_) { largest_ = current_.size(); }
        char* b = current_.data();
        setg(b, b, b + current_.size());
        return traits_type::to_int_type(*gptr());
    }

private:
    std::size_t lines_;
    std::size_t next_ = 0;
    std::function<std::string(std::size_t)> make_;
    std::string current_;
    std::size_t bytes_ = 0;
    std::size_t largest_ = 0;
};

/// A streambuf whose reads throw, as a broken custom stream might.
class ThrowingStreambuf : public std::streambuf {
protected:
    int_type underflow() override { throw std::runtime_error("device unplugged"); }
};

/// "v0,v1,...,v{n-1}" with v_k = f(k).
template <class F>
std::string csv_row(std::size_t n, F f) {
    std::string s;
    for (std::size_t k = 0; k < n; ++k) {
        if (k != 0) { s += ','; }
        s += std::to_string(f(k));
    }
    return s;
}

}  // namespace batdeck_test
