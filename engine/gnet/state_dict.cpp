#include "engine/gnet/state_dict.hpp"

#include <caffe2/serialize/inline_container.h>

#include <cstring>
#include <memory>
#include <set>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"

namespace eta {
namespace {

// ---------------------------------------------------------------------------------------------
// A strict pickle virtual machine for exactly what torch.save(state_dict) produces.

struct Value;
using ValuePtr = std::shared_ptr<Value>;

struct Value {
  enum class Kind {
    kNone,
    kBool,
    kInt,
    kFloat,
    kString,
    kTuple,
    kList,
    kDict,
    kGlobal,
    kStorage,
    kTensor
  };
  Kind kind = Kind::kNone;
  bool boolean = false;
  int64_t integer = 0;
  double real = 0.0;
  std::string text;             // string; "module.name" for a global; storage type
  std::vector<ValuePtr> items;  // tuple / list
  std::vector<std::pair<ValuePtr, ValuePtr>> entries;  // dict (OrderedDict keeps order too)
  bool ordered_dict = false;
  // storage
  std::string storage_key, location;
  int64_t numel = 0;
  // tensor
  ValuePtr storage;
  int64_t offset = 0;
  std::vector<int64_t> sizes, strides;
};

ValuePtr Make(Value::Kind kind) {
  auto v = std::make_shared<Value>();
  v->kind = kind;
  return v;
}

const char* KindName(Value::Kind kind) {
  switch (kind) {
    case Value::Kind::kNone:
      return "None";
    case Value::Kind::kBool:
      return "bool";
    case Value::Kind::kInt:
      return "int";
    case Value::Kind::kFloat:
      return "float";
    case Value::Kind::kString:
      return "str";
    case Value::Kind::kTuple:
      return "tuple";
    case Value::Kind::kList:
      return "list";
    case Value::Kind::kDict:
      return "dict";
    case Value::Kind::kGlobal:
      return "global";
    case Value::Kind::kStorage:
      return "storage";
    case Value::Kind::kTensor:
      return "tensor";
  }
  return "?";
}

const std::set<std::string>& StorageTypes() {
  static const std::set<std::string> types = {
      "torch.FloatStorage", "torch.DoubleStorage", "torch.HalfStorage",  "torch.BFloat16Storage",
      "torch.LongStorage",  "torch.IntStorage",    "torch.ShortStorage", "torch.CharStorage",
      "torch.ByteStorage",  "torch.BoolStorage"};
  return types;
}

class PickleReader {
 public:
  PickleReader(std::string_view bytes, std::string where)
      : bytes_(bytes), where_(std::move(where)) {}

  ValuePtr Run() {
    while (true) {
      const size_t at = pos_;
      const uint8_t op = Byte();
      switch (op) {
        case 0x80: {  // PROTO
          const uint8_t version = Byte();
          if (version > 5)
            FailAt(at, ErrorKind::kUnsupported, "pickle protocol " + std::to_string(version));
          break;
        }
        case 0x95:
          Take(8);
          break;     // FRAME (protocol 4): a length hint only
        case 'c': {  // GLOBAL "module\nname\n"
          const std::string module = Line();
          const std::string name = Line();
          Push(Global(at, module + "." + name));
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          const ValuePtr name = Pop(), module = Pop();
          if (module->kind != Value::Kind::kString || name->kind != Value::Kind::kString) {
            FailAt(at, ErrorKind::kParse, "STACK_GLOBAL expects two strings");
          }
          Push(Global(at, module->text + "." + name->text));
          break;
        }
        case '(':
          marks_.push_back(stack_.size());
          break;
        case ')':
          Push(Make(Value::Kind::kTuple));
          break;
        case 't': {
          auto tuple = Make(Value::Kind::kTuple);
          tuple->items = PopToMark(at);
          Push(tuple);
          break;
        }
        case 0x85:
        case 0x86:
        case 0x87: {  // TUPLE1..3
          const size_t n = op - 0x84;
          if (stack_.size() < n + (marks_.empty() ? 0 : marks_.back()))
            FailAt(at, ErrorKind::kParse, "stack underflow in TUPLE" + std::to_string(n));
          auto tuple = Make(Value::Kind::kTuple);
          tuple->items.assign(stack_.end() - static_cast<long>(n), stack_.end());
          stack_.resize(stack_.size() - n);
          Push(tuple);
          break;
        }
        case '}':
          Push(Make(Value::Kind::kDict));
          break;
        case ']':
          Push(Make(Value::Kind::kList));
          break;
        case 'a': {
          const ValuePtr item = Pop();
          Expect(Top(at), Value::Kind::kList, at, "APPEND target");
          Top(at)->items.push_back(item);
          break;
        }
        case 'e': {
          auto items = PopToMark(at);
          Expect(Top(at), Value::Kind::kList, at, "APPENDS target");
          for (auto& item : items) Top(at)->items.push_back(item);
          break;
        }
        case 's': {
          const ValuePtr value = Pop(), key = Pop();
          SetItem(at, Top(at), key, value);
          break;
        }
        case 'u': {
          auto items = PopToMark(at);
          if (items.size() % 2 != 0)
            FailAt(at, ErrorKind::kParse, "SETITEMS with an odd number of items");
          const ValuePtr dict = Top(at);
          for (size_t i = 0; i < items.size(); i += 2) SetItem(at, dict, items[i], items[i + 1]);
          break;
        }
        case 'b': {  // BUILD: only the state dict's own `_metadata` attribute is accepted
          const ValuePtr state = Pop();
          const ValuePtr target = Top(at);
          if (target->kind != Value::Kind::kDict || !target->ordered_dict ||
              state->kind != Value::Kind::kDict) {
            FailAt(at, ErrorKind::kUnsupported,
                   std::string("BUILD on a ") + KindName(target->kind) +
                       " (only OrderedDict._metadata is expected)");
          }
          for (const auto& [key, value] : state->entries) {
            if (key->kind != Value::Kind::kString || key->text != "_metadata") {
              FailAt(at, ErrorKind::kUnsupported, "BUILD sets an attribute other than _metadata");
            }
          }
          break;
        }
        case 'R': {
          const ValuePtr args = Pop(), callable = Pop();
          Push(Reduce(at, callable, args));
          break;
        }
        case 'Q':
          Push(PersistentLoad(at, Pop()));
          break;
        case 'q':
          Memo(Byte(), at);
          break;
        case 'r':
          Memo(U32(), at);
          break;
        case 0x94:
          Memo(memo_.size(), at);
          break;  // MEMOIZE
        case 'h':
          Push(Recall(Byte(), at));
          break;
        case 'j':
          Push(Recall(U32(), at));
          break;
        case 'J':
          Push(Int(static_cast<int32_t>(U32())));
          break;
        case 'K':
          Push(Int(Byte()));
          break;
        case 'M': {
          const uint32_t lo = Byte(), hi = Byte();
          Push(Int(static_cast<int64_t>(lo | (hi << 8))));
          break;
        }
        case 0x8a: {  // LONG1: little-endian two's complement, up to 8 bytes here
          const uint8_t n = Byte();
          if (n > 8) FailAt(at, ErrorKind::kUnsupported, "integer wider than 64 bits");
          const std::string_view raw = Take(n);
          uint64_t value = 0;
          for (size_t i = 0; i < n; ++i)
            value |= static_cast<uint64_t>(static_cast<uint8_t>(raw[i])) << (8 * i);
          if (n > 0 && n < 8 && (static_cast<uint8_t>(raw[n - 1]) & 0x80))
            value |= ~uint64_t{0} << (8 * n);
          Push(Int(static_cast<int64_t>(value)));
          break;
        }
        case 'G': {  // BINFLOAT, big-endian
          const std::string_view raw = Take(8);
          uint64_t bits = 0;
          for (int i = 0; i < 8; ++i) bits = (bits << 8) | static_cast<uint8_t>(raw[i]);
          auto v = Make(Value::Kind::kFloat);
          std::memcpy(&v->real, &bits, 8);
          Push(v);
          break;
        }
        case 'X':
          Push(String(Take(U32())));
          break;
        case 0x8c:
          Push(String(Take(Byte())));
          break;
        case 0x8d: {
          const uint64_t lo = U32(), hi = U32();
          Push(String(Take(lo | (hi << 32))));
          break;
        }
        case 'N':
          Push(Make(Value::Kind::kNone));
          break;
        case 0x88:
        case 0x89: {
          auto v = Make(Value::Kind::kBool);
          v->boolean = op == 0x88;
          Push(v);
          break;
        }
        case '.': {
          if (stack_.size() != 1 || !marks_.empty()) {
            FailAt(at, ErrorKind::kParse,
                   "STOP with " + std::to_string(stack_.size()) + " values on the stack");
          }
          return stack_.back();
        }
        default: {
          char hex[8];
          std::snprintf(hex, sizeof(hex), "0x%02x", op);
          FailAt(at, ErrorKind::kUnsupported,
                 std::string("pickle opcode ") + hex + " is not part of a torch.save state dict");
        }
      }
    }
  }

 private:
  [[noreturn]] void FailAt(size_t at, ErrorKind kind, const std::string& what) const {
    Fail(kind, where_, what + " (data.pkl byte " + std::to_string(at) + ")");
  }

  std::string_view Take(uint64_t n) {
    if (n > bytes_.size() - pos_) FailAt(pos_, ErrorKind::kParse, "truncated pickle");
    const std::string_view out = bytes_.substr(pos_, n);
    pos_ += n;
    return out;
  }
  uint8_t Byte() { return static_cast<uint8_t>(Take(1)[0]); }
  uint32_t U32() {
    const std::string_view raw = Take(4);
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(raw[i]);
    return v;
  }
  std::string Line() {
    const size_t end = bytes_.find('\n', pos_);
    if (end == std::string_view::npos) FailAt(pos_, ErrorKind::kParse, "truncated pickle (GLOBAL)");
    std::string line(bytes_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return line;
  }

  void Push(ValuePtr v) { stack_.push_back(std::move(v)); }
  ValuePtr Pop() {
    if (stack_.size() <= (marks_.empty() ? 0 : marks_.back())) {
      FailAt(pos_ - 1, ErrorKind::kParse, "pickle stack underflow");
    }
    ValuePtr v = std::move(stack_.back());
    stack_.pop_back();
    return v;
  }
  ValuePtr Top(size_t at) const {
    if (stack_.empty()) FailAt(at, ErrorKind::kParse, "pickle stack underflow");
    return stack_.back();
  }
  std::vector<ValuePtr> PopToMark(size_t at) {
    if (marks_.empty()) FailAt(at, ErrorKind::kParse, "pickle MARK missing");
    const size_t mark = marks_.back();
    marks_.pop_back();
    std::vector<ValuePtr> items(stack_.begin() + static_cast<long>(mark), stack_.end());
    stack_.resize(mark);
    return items;
  }
  void Memo(uint64_t index, size_t at) {
    if (index > (1u << 24)) FailAt(at, ErrorKind::kParse, "memo index out of range");
    if (memo_.size() <= index) memo_.resize(index + 1);
    memo_[index] = Top(at);
  }
  ValuePtr Recall(uint64_t index, size_t at) const {
    if (index >= memo_.size() || !memo_[index]) {
      FailAt(at, ErrorKind::kParse, "memo entry " + std::to_string(index) + " was never stored");
    }
    return memo_[index];
  }
  static ValuePtr Int(int64_t i) {
    auto v = Make(Value::Kind::kInt);
    v->integer = i;
    return v;
  }
  static ValuePtr String(std::string_view s) {
    auto v = Make(Value::Kind::kString);
    v->text = std::string(s);
    return v;
  }
  void Expect(const ValuePtr& v, Value::Kind kind, size_t at, const std::string& what) const {
    if (v->kind != kind) {
      FailAt(at, ErrorKind::kParse,
             what + " is a " + KindName(v->kind) + ", expected " + KindName(kind));
    }
  }

  ValuePtr Global(size_t at, const std::string& name) const {
    if (name != "collections.OrderedDict" && name != "torch._utils._rebuild_tensor_v2" &&
        StorageTypes().count(name) == 0) {
      FailAt(at, ErrorKind::kUnsupported,
             "pickle refers to '" + name +
                 "'; only plain state dicts (torch.save(model.state_dict())) are supported");
    }
    auto v = Make(Value::Kind::kGlobal);
    v->text = name;
    return v;
  }

  void SetItem(size_t at, const ValuePtr& dict, const ValuePtr& key, const ValuePtr& value) const {
    Expect(dict, Value::Kind::kDict, at, "SETITEM target");
    dict->entries.emplace_back(key, value);
  }

  static std::vector<int64_t> IntTuple(const ValuePtr& v, bool& ok) {
    std::vector<int64_t> out;
    ok = v->kind == Value::Kind::kTuple;
    if (!ok) return out;
    for (const auto& item : v->items) {
      if (item->kind != Value::Kind::kInt) {
        ok = false;
        return out;
      }
      out.push_back(item->integer);
    }
    return out;
  }

  ValuePtr Reduce(size_t at, const ValuePtr& callable, const ValuePtr& args) const {
    if (callable->kind != Value::Kind::kGlobal) {
      FailAt(at, ErrorKind::kParse, std::string("REDUCE calls a ") + KindName(callable->kind));
    }
    Expect(args, Value::Kind::kTuple, at, "REDUCE arguments");
    if (callable->text == "collections.OrderedDict") {
      if (!args->items.empty())
        FailAt(at, ErrorKind::kUnsupported, "OrderedDict built with arguments");
      auto dict = Make(Value::Kind::kDict);
      dict->ordered_dict = true;
      return dict;
    }
    if (callable->text == "torch._utils._rebuild_tensor_v2") {
      // (storage, storage_offset, size, stride, requires_grad, backward_hooks[, metadata])
      const auto& a = args->items;
      if (a.size() != 6 && a.size() != 7) {
        FailAt(at, ErrorKind::kUnsupported,
               "_rebuild_tensor_v2 with " + std::to_string(a.size()) + " arguments, expected 6");
      }
      auto tensor = Make(Value::Kind::kTensor);
      bool sizes_ok = false, strides_ok = false;
      tensor->sizes = IntTuple(a[2], sizes_ok);
      tensor->strides = IntTuple(a[3], strides_ok);
      if (a[0]->kind != Value::Kind::kStorage || a[1]->kind != Value::Kind::kInt || !sizes_ok ||
          !strides_ok || tensor->sizes.size() != tensor->strides.size() ||
          a[4]->kind != Value::Kind::kBool) {
        FailAt(at, ErrorKind::kParse, "malformed _rebuild_tensor_v2 arguments");
      }
      if (!(a[5]->kind == Value::Kind::kDict && a[5]->entries.empty())) {
        FailAt(at, ErrorKind::kUnsupported, "tensor with backward hooks");
      }
      if (a.size() == 7 && !(a[6]->kind == Value::Kind::kNone ||
                             (a[6]->kind == Value::Kind::kDict && a[6]->entries.empty()))) {
        FailAt(at, ErrorKind::kUnsupported, "tensor with python metadata");
      }
      tensor->storage = a[0];
      tensor->offset = a[1]->integer;
      return tensor;
    }
    FailAt(at, ErrorKind::kUnsupported, "REDUCE of '" + callable->text + "'");
  }

  ValuePtr PersistentLoad(size_t at, const ValuePtr& pid) const {
    // ('storage', storage_type, key, location, numel)
    const auto& p = pid->items;
    if (pid->kind != Value::Kind::kTuple || p.size() != 5 || p[0]->kind != Value::Kind::kString ||
        p[0]->text != "storage" || p[1]->kind != Value::Kind::kGlobal ||
        StorageTypes().count(p[1]->text) == 0 || p[2]->kind != Value::Kind::kString ||
        p[3]->kind != Value::Kind::kString || p[4]->kind != Value::Kind::kInt ||
        p[4]->integer < 0) {
      FailAt(at, ErrorKind::kParse,
             "persistent id is not ('storage', storage_type, key, location, numel)");
    }
    auto storage = Make(Value::Kind::kStorage);
    storage->text = p[1]->text;
    storage->storage_key = p[2]->text;
    storage->location = p[3]->text;
    storage->numel = p[4]->integer;
    return storage;
  }

  std::string_view bytes_;
  std::string where_;
  size_t pos_ = 0;
  std::vector<ValuePtr> stack_;
  std::vector<size_t> marks_;
  std::vector<ValuePtr> memo_;
};

// ---------------------------------------------------------------------------------------------
// Pickle writer: the same opcodes torch.save emits (protocol 2, no memo).

class PickleWriter {
 public:
  void Op(char op) { out_.push_back(op); }
  void Global(const std::string& module, const std::string& name) {
    Op('c');
    out_ += module + "\n" + name + "\n";
  }
  void Unicode(const std::string& s) {
    Op('X');
    U32(static_cast<uint32_t>(s.size()));
    out_ += s;
  }
  void Int(int64_t v) {
    if (v < INT32_MIN || v > INT32_MAX)
      Fail(ErrorKind::kResource, "state dict", "integer too large");
    Op('J');
    U32(static_cast<uint32_t>(static_cast<int32_t>(v)));
  }
  void IntTuple(const std::vector<int64_t>& values) {
    if (values.empty()) {
      Op(')');
      return;
    }
    Op('(');
    for (int64_t v : values) Int(v);
    Op('t');
  }
  std::string Finish() { return std::move(out_); }

 private:
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  std::string out_;
};

std::string FirstLine(const std::string& s) {
  const size_t end = s.find('\n');
  return end == std::string::npos ? s : s.substr(0, end);
}

}  // namespace

int64_t NamedTensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string NamedTensor::ShapeString() const {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

const NamedTensor* StateDict::Find(std::string_view name) const {
  for (const auto& t : tensors) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

StateDict ParseStateDictPickle(std::string_view pickle,
                               const std::function<std::string(const std::string&)>& read_record,
                               std::string_view where) {
  const std::string source(where);
  PickleReader reader(pickle, source);
  const ValuePtr root = reader.Run();
  if (root->kind != Value::Kind::kDict) {
    Fail(ErrorKind::kUnsupported, source,
         std::string("data.pkl holds a ") + KindName(root->kind) +
             ", expected the OrderedDict of torch.save(model.state_dict())");
  }
  StateDict state;
  std::map<std::string, std::string> storages;  // key -> bytes, read once
  std::set<std::string> names;
  for (const auto& [key, value] : root->entries) {
    if (key->kind != Value::Kind::kString) {
      Fail(ErrorKind::kInvalid, source, std::string("state dict key is a ") + KindName(key->kind));
    }
    const std::string& name = key->text;
    const std::string entry = source + ": entry '" + name + "'";
    if (!names.insert(name).second) Fail(ErrorKind::kInvalid, entry, "duplicate key");
    if (value->kind != Value::Kind::kTensor) {
      Fail(ErrorKind::kInvalid, entry,
           std::string("is a ") + KindName(value->kind) + ", expected a tensor");
    }
    const Value& storage = *value->storage;
    if (storage.text != "torch.FloatStorage") {
      Fail(ErrorKind::kUnsupported, entry,
           "has storage type " + storage.text + "; only float32 (torch.FloatStorage) is supported");
    }
    auto it = storages.find(storage.storage_key);
    if (it == storages.end()) {
      std::string bytes = read_record("data/" + storage.storage_key);
      if (bytes.size() != static_cast<size_t>(storage.numel) * sizeof(float)) {
        Fail(ErrorKind::kParse, entry,
             "storage record data/" + storage.storage_key + " has " + std::to_string(bytes.size()) +
                 " bytes, expected " + std::to_string(storage.numel * 4));
      }
      it = storages.emplace(storage.storage_key, std::move(bytes)).first;
    }
    NamedTensor tensor;
    tensor.name = name;
    tensor.shape = value->sizes;
    int64_t numel = 1, last = value->offset;
    for (size_t d = 0; d < value->sizes.size(); ++d) {
      if (value->sizes[d] < 0 || value->strides[d] < 0)
        Fail(ErrorKind::kInvalid, entry, "negative size or stride");
      numel *= value->sizes[d];
      if (value->sizes[d] > 0) last += (value->sizes[d] - 1) * value->strides[d];
    }
    if (numel > 0 && (value->offset < 0 || last >= storage.numel)) {
      Fail(ErrorKind::kInvalid, entry, "tensor view reaches outside its storage");
    }
    const float* data = reinterpret_cast<const float*>(it->second.data());
    tensor.values.resize(static_cast<size_t>(numel));
    // Strided gather into a contiguous copy (little-endian host assumed, as torch.save writes).
    std::vector<int64_t> index(value->sizes.size(), 0);
    for (int64_t flat = 0; flat < numel; ++flat) {
      int64_t source_index = value->offset;
      for (size_t d = 0; d < index.size(); ++d) source_index += index[d] * value->strides[d];
      std::memcpy(&tensor.values[static_cast<size_t>(flat)], data + source_index, sizeof(float));
      for (size_t d = index.size(); d-- > 0;) {
        if (++index[d] < value->sizes[d]) break;
        index[d] = 0;
      }
    }
    state.tensors.push_back(std::move(tensor));
  }
  return state;
}

std::string SerializeStateDictPickle(const StateDict& state) {
  PickleWriter w;
  w.Op('\x80');
  w.Op('\x02');
  w.Global("collections", "OrderedDict");
  w.Op(')');
  w.Op('R');
  w.Op('(');
  for (size_t i = 0; i < state.tensors.size(); ++i) {
    const NamedTensor& t = state.tensors[i];
    if (static_cast<int64_t>(t.values.size()) != t.numel()) {
      Fail(ErrorKind::kInvalid, "state dict entry '" + t.name + "'",
           "holds " + std::to_string(t.values.size()) + " values for shape " + t.ShapeString());
    }
    std::vector<int64_t> strides(t.shape.size(), 1);
    for (size_t d = t.shape.size(); d-- > 1;)
      strides[d - 1] = strides[d] * std::max<int64_t>(t.shape[d], 1);
    w.Unicode(t.name);
    w.Global("torch._utils", "_rebuild_tensor_v2");
    w.Op('(');
    w.Op('(');
    w.Unicode("storage");
    w.Global("torch", "FloatStorage");
    w.Unicode(std::to_string(i));
    w.Unicode("cpu");
    w.Int(t.numel());
    w.Op('t');
    w.Op('Q');
    w.Int(0);
    w.IntTuple(t.shape);
    w.IntTuple(strides);
    w.Op('\x89');
    w.Global("collections", "OrderedDict");
    w.Op(')');
    w.Op('R');
    w.Op('t');
    w.Op('R');
  }
  w.Op('u');
  w.Op('.');
  return w.Finish();
}

StateDictArchive ReadStateDictArchive(const std::filesystem::path& path) {
  const std::string where = path.string();
  const std::string bytes = ReadFile(path);  // kNotFound / kIo for missing files
  const std::string head = bytes.substr(0, 4);
  if (head.size() < 4 || head.compare(0, 2, "PK") != 0) {
    if (!head.empty() && static_cast<uint8_t>(head[0]) == 0x80) {
      Fail(ErrorKind::kUnsupported, where,
           "legacy (pre-1.6, non-zip) torch.save format; re-save it with a current PyTorch");
    }
    Fail(ErrorKind::kParse, where, "not a zip archive (torch.save >= 1.6 writes one)");
  }
  StateDictArchive archive;
  try {
    std::istringstream stream(bytes);
    caffe2::serialize::PyTorchStreamReader reader(&stream);
    auto record = [&](const std::string& name) -> std::string {
      if (!reader.hasRecord(name))
        Fail(ErrorKind::kParse, where, "archive has no record '" + name + "'");
      auto [data, size] = reader.getRecord(name);
      return std::string(static_cast<const char*>(data.get()), size);
    };
    if (reader.hasRecord("byteorder") && record("byteorder") != "little") {
      Fail(ErrorKind::kUnsupported, where, "big-endian archive");
    }
    const std::string pickle = record("data.pkl");
    archive.state = ParseStateDictPickle(pickle, record, where);
    for (const std::string& name : reader.getAllRecords()) {
      if (name == "data.pkl" || name == "version" || name == "byteorder" ||
          name.rfind("data/", 0) == 0 || name.rfind(".data/", 0) == 0) {
        continue;
      }
      archive.extra_records[name] = record(name);
    }
  } catch (const c10::Error& e) {
    Fail(ErrorKind::kParse, where,
         "corrupt or truncated archive: " + FirstLine(e.what_without_backtrace()));
  }
  return archive;
}

void WriteStateDictArchive(const std::filesystem::path& path, const StateDict& state,
                           const std::map<std::string, std::string>& extra_records) {
  const std::string pickle = SerializeStateDictPickle(state);
  std::string bytes;
  try {
    caffe2::serialize::PyTorchStreamWriter writer([&](const void* data, size_t size) {
      bytes.append(static_cast<const char*>(data), size);
      return size;
    });
    writer.writeRecord("data.pkl", pickle.data(), pickle.size());
    for (size_t i = 0; i < state.tensors.size(); ++i) {
      const auto& values = state.tensors[i].values;
      writer.writeRecord("data/" + std::to_string(i), values.data(), values.size() * sizeof(float));
    }
    for (const auto& [name, content] : extra_records) {
      if (name == "data.pkl" || name == "version" || name.rfind("data/", 0) == 0) {
        Fail(ErrorKind::kInvalid, path.string(), "extra record name '" + name + "' is reserved");
      }
      writer.writeRecord(name, content.data(), content.size());
    }
    writer.writeEndOfFile();
  } catch (const c10::Error& e) {
    Fail(ErrorKind::kIo, path.string(),
         "cannot build archive: " + FirstLine(e.what_without_backtrace()));
  }
  WriteFileAtomic(path, bytes);
}

}  // namespace eta
