// SDO server: expedited read/write of small values, segmented download into a static buffer
// (the scene upload), segmented upload of strings. One request, one answer; a transfer idle
// for longer than the timeout is aborted (0x05040000). Toggle errors (duplicate or missing
// segments), size mismatches and overflows abort the transfer and discard the partial data:
// nothing reaches the object until the last segment arrived and the totals agree.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/link/frame.hpp"
#include "firmware/link/protocol.hpp"

namespace exo::link {

// What the server reads and writes; implemented by the application glue.
class ObjectDictionary {
 public:
  // 0 or an abort code. size: bytes of the value (1, 2 or 4); on write 0 when the client did
  // not indicate the size (the expedited s bit clear).
  virtual std::uint32_t read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value, std::uint8_t& size) = 0;
  virtual std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) = 0;
  // A string object (segmented upload) or nullptr.
  virtual const char* read_string(std::uint16_t index, std::uint8_t sub) = 0;
  // True if (index, sub) takes segmented downloads.
  virtual bool is_domain(std::uint16_t index, std::uint8_t sub) = 0;
  // A complete segmented download. 0 or the abort code that refuses it.
  virtual std::uint32_t write_domain(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data, std::size_t n) = 0;

 protected:
  ~ObjectDictionary() = default;
};

struct SdoCounters {
  std::uint32_t requests = 0, aborts_sent = 0, aborts_received = 0, toggle_errors = 0, timeouts = 0;
  std::uint32_t domains_completed = 0, domains_refused = 0;
  std::uint32_t last_abort = 0;
};

class SdoServer {
 public:
  static constexpr std::uint64_t kDefaultTimeoutNs = 1'000'000'000;

  // buffer receives segmented downloads (static storage owned by the caller).
  SdoServer(std::uint8_t* buffer, std::size_t cap, std::uint8_t node) : buf_(buffer), cap_(cap), node_(node) {}
  void set_node(std::uint8_t node) { node_ = node; }
  void set_timeout_ns(std::uint64_t t) { timeout_ns_ = t; }

  // Handles one request (id 0x600+N; the caller checks the id). Returns true with the answer.
  bool handle(const CanFrame& req, std::uint64_t now_ns, ObjectDictionary& od, CanFrame& resp);
  // Aborts a transfer idle for longer than the timeout. Returns true with the abort frame.
  bool poll(std::uint64_t now_ns, CanFrame& resp);
  void reset() { state_ = State::kIdle; }

  bool busy() const { return state_ != State::kIdle; }
  std::size_t received() const { return got_; }
  std::size_t expected() const { return want_; }
  const SdoCounters& counters() const { return c_; }

 private:
  enum class State : std::uint8_t { kIdle, kDownload, kUpload };
  CanFrame abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code);
  // One handler per client command specifier; each returns the answer.
  CanFrame initiate_download(const CanFrame& req, ObjectDictionary& od);
  CanFrame download_segment(const CanFrame& req, ObjectDictionary& od);
  CanFrame initiate_upload(const CanFrame& req, ObjectDictionary& od);
  CanFrame upload_segment(const CanFrame& req);
  CanFrame segment_ack(std::uint8_t toggle) const;
  std::uint32_t tx_id() const { return cob_id(Function::kSdoTx, node_); }

  std::uint8_t* buf_;
  std::size_t cap_;
  std::uint8_t node_;
  std::uint64_t timeout_ns_ = kDefaultTimeoutNs;
  State state_ = State::kIdle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint8_t toggle_ = 0;
  std::size_t want_ = 0, got_ = 0;
  bool size_known_ = false;
  const char* up_ = nullptr;  // upload source
  std::uint64_t last_ns_ = 0;
  SdoCounters c_{};
};

}  // namespace exo::link
