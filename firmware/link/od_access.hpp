// The SDO server's view of the object dictionary, driven by od_table.hpp: existence, access,
// size and range are checked here, from the table, with CiA 301's abort codes, before the
// application glue (a VarStore) sees a value. Order of the checks as CANopenNode's
// CO_SDOserver.c does them: object, sub-index, access, length, then the value's range.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/link/od_table.hpp"
#include "firmware/link/sdo_server.hpp"

namespace exo::link {

// Where the values live (implemented by the application glue).
class VarStore {
 public:
  virtual std::uint32_t get(od::Var v, std::uint8_t arg) = 0;
  // After the table's checks: 0, or an abort code for what the table cannot say (e.g. a host
  // node id equal to this node's).
  virtual std::uint32_t set(od::Var v, std::uint8_t arg, std::uint32_t value) = 0;
  virtual const char* get_string(od::Var v) = 0;
  virtual std::uint32_t write_domain(od::Var v, const std::uint8_t* data, std::size_t n) = 0;

 protected:
  ~VarStore() = default;
};

class TableDictionary final : public ObjectDictionary {
 public:
  explicit TableDictionary(VarStore& store) : store_(store) {}
  void set_node(std::uint8_t node) { node_ = node; }

  std::uint32_t read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value, std::uint8_t& size) override;
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) override;
  const char* read_string(std::uint16_t index, std::uint8_t sub) override;
  bool is_domain(std::uint16_t index, std::uint8_t sub) override;
  std::uint32_t write_domain(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data, std::size_t n) override;

 private:
  // The entry, or 0 with e = nullptr and the abort code (no object / no sub-index).
  std::uint32_t lookup(std::uint16_t index, std::uint8_t sub, const od::Entry*& e) const;
  VarStore& store_;
  std::uint8_t node_ = 1;
};

// The range check of a writable entry: 0, 0x06090031 above, 0x06090032 below.
std::uint32_t range_check(const od::Entry& e, std::uint32_t value);

}  // namespace exo::link
