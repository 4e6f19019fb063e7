#include "firmware/link/sdo_server.hpp"

#include <cstring>

namespace exo::link {

using namespace sdo;

CanFrame SdoServer::abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  state_ = State::kIdle;
  ++c_.aborts_sent;
  c_.last_abort = code;
  return encode_abort(tx_id(), index, sub, code);
}

bool SdoServer::handle(const CanFrame& req, std::uint64_t now_ns, ObjectDictionary& od, CanFrame& resp) {
  ++c_.requests;
  last_ns_ = now_ns;
  if (req.len != 8 || req.remote) {
    resp = abort(index_, sub_, abort_code::kUnknownCommand);
    return true;
  }
  const std::uint8_t cmd = req.data[0];
  const std::uint8_t ccs = cmd & 0xE0u;
  const std::uint16_t index = get_u16(&req.data[1]);
  const std::uint8_t sub = req.data[3];

  if (ccs == kCsAbort) {  // the client gave up: no answer
    state_ = State::kIdle;
    ++c_.aborts_received;
    return false;
  }

  if (ccs == kCcsInitiateDownload) {
    state_ = State::kIdle;  // a new initiate replaces any transfer in progress
    index_ = index;
    sub_ = sub;
    if (cmd & kExpedited) {
      const std::uint8_t size = (cmd & kSizeSet) ? static_cast<std::uint8_t>(4 - ((cmd >> 2) & 3u)) : 4;
      std::uint32_t v = get_u32(&req.data[4]);
      if (size < 4) v &= (1u << (8 * size)) - 1u;
      const std::uint32_t code = od.write(index, sub, v, size);
      if (code != 0) {
        resp = abort(index, sub, code);
        return true;
      }
      resp = encode_sdo(tx_id(), kScsInitiateDownload, index, sub, 0);
      return true;
    }
    if (!od.is_domain(index, sub)) {
      resp = abort(index, sub, abort_code::kLength);
      return true;
    }
    size_known_ = (cmd & kSizeSet) != 0;
    want_ = size_known_ ? get_u32(&req.data[4]) : 0;
    if (want_ > cap_) {
      resp = abort(index, sub, abort_code::kOutOfMemory);
      return true;
    }
    got_ = 0;
    toggle_ = 0;
    state_ = State::kDownload;
    resp = encode_sdo(tx_id(), kScsInitiateDownload, index, sub, 0);
    return true;
  }

  if (ccs == kCcsDownloadSegment) {
    if (state_ != State::kDownload) {
      resp = abort(index_, sub_, abort_code::kUnknownCommand);
      return true;
    }
    const std::uint8_t t = cmd & kToggle;
    if (t != toggle_) {  // a segment repeated or one lost: the data cannot be trusted
      ++c_.toggle_errors;
      resp = abort(index_, sub_, abort_code::kToggle);
      return true;
    }
    const std::size_t n = 7u - ((cmd >> 1) & 7u);
    const std::size_t limit = size_known_ ? want_ : cap_;
    if (got_ + n > limit) {
      resp = abort(index_, sub_, size_known_ ? abort_code::kLength : abort_code::kOutOfMemory);
      return true;
    }
    std::memcpy(buf_ + got_, &req.data[1], n);
    got_ += n;
    toggle_ ^= kToggle;
    if (!(cmd & kLast)) {
      resp = make_frame(tx_id(), 8);
      resp.data[0] = static_cast<std::uint8_t>(kScsDownloadSegment | t);
      return true;
    }
    if (size_known_ && got_ != want_) {
      resp = abort(index_, sub_, abort_code::kLength);
      return true;
    }
    // Complete: only now does the object see the data (the scene is checked and admitted here).
    const std::uint32_t code = od.write_domain(index_, sub_, buf_, got_);
    state_ = State::kIdle;
    if (code != 0) {
      ++c_.domains_refused;
      resp = abort(index_, sub_, code);
      return true;
    }
    ++c_.domains_completed;
    resp = make_frame(tx_id(), 8);
    resp.data[0] = static_cast<std::uint8_t>(kScsDownloadSegment | t);
    return true;
  }

  if (ccs == kCcsInitiateUpload) {
    state_ = State::kIdle;
    index_ = index;
    sub_ = sub;
    if (const char* s = od.read_string(index, sub)) {
      up_ = s;
      want_ = std::strlen(s);
      got_ = 0;
      toggle_ = 0;
      state_ = State::kUpload;
      resp = encode_sdo(tx_id(), static_cast<std::uint8_t>(kScsInitiateUpload | kSizeSet), index, sub,
                        static_cast<std::uint32_t>(want_));
      return true;
    }
    std::uint32_t v = 0;
    std::uint8_t size = 4;
    const std::uint32_t code = od.read(index, sub, v, size);
    if (code != 0) {
      resp = abort(index, sub, code);
      return true;
    }
    if (size < 1 || size > 4) size = 4;
    const std::uint8_t c = static_cast<std::uint8_t>(kScsInitiateUpload | ((4u - size) << 2) | kExpedited | kSizeSet);
    resp = encode_sdo(tx_id(), c, index, sub, v);
    return true;
  }

  if (ccs == kCcsUploadSegment) {
    if (state_ != State::kUpload) {
      resp = abort(index_, sub_, abort_code::kUnknownCommand);
      return true;
    }
    const std::uint8_t t = cmd & kToggle;
    if (t != toggle_) {
      ++c_.toggle_errors;
      resp = abort(index_, sub_, abort_code::kToggle);
      return true;
    }
    const std::size_t left = want_ - got_;
    const std::size_t n = left < 7 ? left : 7;
    const bool last = got_ + n == want_;
    const std::uint8_t c =
        static_cast<std::uint8_t>(kScsUploadSegment | t | ((7u - n) << 1) | (last ? kLast : 0u));
    resp = encode_segment(tx_id(), c, reinterpret_cast<const std::uint8_t*>(up_) + got_, n);
    got_ += n;
    toggle_ ^= kToggle;
    if (last) state_ = State::kIdle;
    return true;
  }

  resp = abort(index, sub, abort_code::kUnknownCommand);
  return true;
}

bool SdoServer::poll(std::uint64_t now_ns, CanFrame& resp) {
  if (state_ == State::kIdle || now_ns - last_ns_ <= timeout_ns_) return false;
  ++c_.timeouts;
  resp = abort(index_, sub_, abort_code::kTimeout);
  return true;
}

}  // namespace exo::link
