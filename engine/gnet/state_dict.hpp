#pragma once
// PyTorch state dicts on disk, without Python: the zip archive torch.save(model.state_dict())
// writes (torch >= 1.6), read and written here.
//
// The archive holds `<name>/data.pkl` (a protocol-2 pickle of a collections.OrderedDict mapping
// parameter names to tensors built by torch._utils._rebuild_tensor_v2, whose storages are
// persistent ids ('storage', torch.FloatStorage, key, location, numel)) and one raw little-endian
// record `<name>/data/<key>` per storage. libtorch 1.13's torch::pickle_load returns None for this
// OrderedDict, so the pickle is interpreted by a small strict reader of our own: any opcode,
// global or structure outside that shape is an Error naming it, never a silent guess.
//
// Torch-free header; the implementation uses only libtorch's zip container.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace eta {

struct NamedTensor {
  std::string name;
  std::vector<int64_t> shape;
  std::vector<float> values;  // row-major (contiguous) copy

  int64_t numel() const;
  std::string ShapeString() const;  // e.g. "[32, 1, 9, 9]"
};

struct StateDict {
  std::vector<NamedTensor> tensors;  // in file order

  const NamedTensor* Find(std::string_view name) const;
};

struct StateDictArchive {
  StateDict state;
  // Other records of the archive by name (without the archive folder), e.g. our checkpoint
  // metadata "eta_metadata.json". data.pkl, data/* and version are not listed.
  std::map<std::string, std::string> extra_records;
};

// Interprets data.pkl. `read_record(name)` returns the bytes of record "data/<key>" (name given
// with the "data/" prefix); `where` names the source in errors. Error kinds: kParse for malformed
// or truncated pickles and storages, kUnsupported for valid pickles that are not a plain float32
// state dict (other dtypes, whole modules, unknown globals), kInvalid for entries that are not
// tensors or views out of their storage.
StateDict ParseStateDictPickle(std::string_view pickle,
                               const std::function<std::string(const std::string&)>& read_record,
                               std::string_view where);

// The pickle torch.save would write for `state` with storages keyed "0", "1", ...
std::string SerializeStateDictPickle(const StateDict& state);

// Reads a torch.save zip archive. kNotFound for a missing file, kParse for a corrupt/truncated
// archive, kUnsupported for the legacy (pre-1.6, non-zip) format.
StateDictArchive ReadStateDictArchive(const std::filesystem::path& path);

// Writes an archive that torch.load() reads back as an OrderedDict (extra records included),
// atomically.
void WriteStateDictArchive(const std::filesystem::path& path, const StateDict& state,
                           const std::map<std::string, std::string>& extra_records = {});

}  // namespace eta
