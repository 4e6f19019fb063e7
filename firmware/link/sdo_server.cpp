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

CanFrame SdoServer::segment_ack(std::uint8_t toggle) const {
  CanFrame f = make_frame(tx_id(), 8);
  f.data[0] = static_cast<std::uint8_t>(kScsDownloadSegment | toggle);
  return f;
}

bool SdoServer::handle(const CanFrame& req, std::uint64_t now_ns, ObjectDictionary& od, CanFrame& resp) {
  ++c_.requests;
  last_ns_ = now_ns;
  if (req.len != 8 || req.remote) {
    resp = abort(index_, sub_, abort_code::kUnknownCommand);
    return true;
  }
  switch (req.data[0] & 0xE0u) {
    case kCsAbort:  // the client gave up: no answer
      state_ = State::kIdle;
      ++c_.aborts_received;
      return false;
    case kCcsInitiateDownload: resp = initiate_download(req, od); return true;
    case kCcsDownloadSegment: resp = download_segment(req, od); return true;
    case kCcsInitiateUpload: resp = initiate_upload(req, od); return true;
    case kCcsUploadSegment: resp = upload_segment(req); return true;
    default: resp = abort(get_u16(&req.data[1]), req.data[3], abort_code::kUnknownCommand); return true;
  }
}

CanFrame SdoServer::initiate_download(const CanFrame& req, ObjectDictionary& od) {
  const std::uint8_t cmd = req.data[0];
  state_ = State::kIdle;  // a new initiate replaces any transfer in progress
  index_ = get_u16(&req.data[1]);
  sub_ = req.data[3];
  if (cmd & kExpedited) {
    // Size 0: not indicated (the object's own size is taken).
    const std::uint8_t size = (cmd & kSizeSet) ? static_cast<std::uint8_t>(4 - ((cmd >> 2) & 3u)) : 0;
    std::uint32_t v = get_u32(&req.data[4]);
    if (size != 0 && size < 4) v &= (1u << (8 * size)) - 1u;
    const std::uint32_t code = od.write(index_, sub_, v, size);
    if (code != 0) return abort(index_, sub_, code);
    return encode_sdo(tx_id(), kScsInitiateDownload, index_, sub_, 0);
  }
  if (!od.is_domain(index_, sub_)) return abort(index_, sub_, abort_code::kLength);  // values: expedited only
  size_known_ = (cmd & kSizeSet) != 0;
  want_ = size_known_ ? get_u32(&req.data[4]) : 0;
  if (want_ > cap_) return abort(index_, sub_, abort_code::kOutOfMemory);
  got_ = 0;
  toggle_ = 0;
  state_ = State::kDownload;
  return encode_sdo(tx_id(), kScsInitiateDownload, index_, sub_, 0);
}

CanFrame SdoServer::download_segment(const CanFrame& req, ObjectDictionary& od) {
  const std::uint8_t cmd = req.data[0];
  if (state_ != State::kDownload) return abort(index_, sub_, abort_code::kUnknownCommand);
  const std::uint8_t t = cmd & kToggle;
  if (t != toggle_) {  // a segment repeated or one lost: the data cannot be trusted
    ++c_.toggle_errors;
    return abort(index_, sub_, abort_code::kToggle);
  }
  const std::size_t n = 7u - ((cmd >> 1) & 7u);
  const std::size_t limit = size_known_ ? want_ : cap_;
  if (got_ + n > limit) return abort(index_, sub_, size_known_ ? abort_code::kLength : abort_code::kOutOfMemory);
  std::memcpy(buf_ + got_, &req.data[1], n);
  got_ += n;
  toggle_ ^= kToggle;
  if (!(cmd & kLast)) return segment_ack(t);
  if (size_known_ && got_ != want_) return abort(index_, sub_, abort_code::kLength);
  // Complete: only now does the object see the data (the scene is checked and admitted here).
  const std::uint32_t code = od.write_domain(index_, sub_, buf_, got_);
  state_ = State::kIdle;
  if (code != 0) {
    ++c_.domains_refused;
    return abort(index_, sub_, code);
  }
  ++c_.domains_completed;
  return segment_ack(t);
}

CanFrame SdoServer::initiate_upload(const CanFrame& req, ObjectDictionary& od) {
  state_ = State::kIdle;
  index_ = get_u16(&req.data[1]);
  sub_ = req.data[3];
  if (const char* s = od.read_string(index_, sub_)) {
    up_ = s;
    want_ = std::strlen(s);
    got_ = 0;
    toggle_ = 0;
    state_ = State::kUpload;
    return encode_sdo(tx_id(), static_cast<std::uint8_t>(kScsInitiateUpload | kSizeSet), index_, sub_,
                      static_cast<std::uint32_t>(want_));
  }
  std::uint32_t v = 0;
  std::uint8_t size = 4;
  const std::uint32_t code = od.read(index_, sub_, v, size);
  if (code != 0) return abort(index_, sub_, code);
  if (size < 1 || size > 4) size = 4;
  const std::uint8_t c = static_cast<std::uint8_t>(kScsInitiateUpload | ((4u - size) << 2) | kExpedited | kSizeSet);
  return encode_sdo(tx_id(), c, index_, sub_, v);
}

CanFrame SdoServer::upload_segment(const CanFrame& req) {
  if (state_ != State::kUpload) return abort(index_, sub_, abort_code::kUnknownCommand);
  const std::uint8_t t = req.data[0] & kToggle;
  if (t != toggle_) {
    ++c_.toggle_errors;
    return abort(index_, sub_, abort_code::kToggle);
  }
  const std::size_t left = want_ - got_;
  const std::size_t n = left < 7 ? left : 7;
  const bool last = got_ + n == want_;
  const std::uint8_t c = static_cast<std::uint8_t>(kScsUploadSegment | t | ((7u - n) << 1) | (last ? kLast : 0u));
  CanFrame resp = encode_segment(tx_id(), c, reinterpret_cast<const std::uint8_t*>(up_) + got_, n);
  got_ += n;
  toggle_ ^= kToggle;
  if (last) state_ = State::kIdle;
  return resp;
}

bool SdoServer::poll(std::uint64_t now_ns, CanFrame& resp) {
  if (state_ == State::kIdle || now_ns - last_ns_ <= timeout_ns_) return false;
  ++c_.timeouts;
  resp = abort(index_, sub_, abort_code::kTimeout);
  return true;
}

}  // namespace exo::link
