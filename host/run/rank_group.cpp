#include "host/run/rank_group.hpp"

#include <cstdint>
#include <stdexcept>

#include "memtube/byte_codec.hpp"
#include "memtube/run_config.hpp"
#include "memtube/run_driver.hpp"

namespace memtube {

bool RankGroup::agree(bool stop_wanted) {
  if (alone()) {
    if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
    return stop_wanted;
  }
  // Kinds: 0 none, 1 RunFailure, 2 ConfigError, 3 any other error.
  std::int32_t kind = 0;
  std::string message;
  if (pending_) {
    try {
      std::rethrow_exception(pending_);
    } catch (const ConfigError& e) {
      kind = 2, message = e.what();
    } catch (const RunFailure& e) {
      kind = 1, message = e.what();
    } catch (const std::exception& e) {
      kind = 3, message = e.what();
    } catch (...) {
      kind = 3, message = "unknown error";
    }
  }
  ByteWriter out;
  out.put<std::uint8_t>(stop_wanted ? 1 : 0).put(kind).put_string(message);
  const std::vector<Bytes> all = comm_.all_gather(out.bytes());
  bool stop = false;
  int failed_rank = -1;
  std::int32_t failed_kind = 0;
  std::string failed_message;
  for (std::size_t k = 0; k < all.size(); ++k) {
    ByteReader in(all[k]);
    stop = in.get<std::uint8_t>() != 0 || stop;
    const auto their_kind = in.get<std::int32_t>();
    const std::string their_message = in.get_string();
    if (their_kind != 0 && failed_rank < 0)
      failed_rank = static_cast<int>(k), failed_kind = their_kind, failed_message = their_message;
  }
  if (failed_rank < 0) return stop;
  if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
  if (failed_kind == 2) throw ConfigError(failed_message);
  const std::string text = failed_message + " (on rank " + std::to_string(failed_rank) + ")";
  if (failed_kind == 1) throw RunFailure(text);
  throw std::runtime_error(text);
}

int RankGroup::sum(int mine) {
  if (alone()) return mine;
  ByteWriter message;
  message.put<std::int32_t>(mine);
  int total = 0;
  for (const Bytes& b : comm_.all_gather(message.bytes())) {
    ByteReader in(b);
    total += in.get<std::int32_t>();
  }
  return total;
}

}  // namespace memtube
