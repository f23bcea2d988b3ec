// The pickled states' bytes (state.hpp): the tag, JSON as CBOR, a scenario as its settings.
#include "state.hpp"

#include "softpinch/io/scenario.hpp"

namespace softpinch::python {

namespace {

// What a state starts with: "softpinch VERSION CLASS\n".
std::string header(std::string_view tag) { return "softpinch " SOFTPINCH_VERSION " " + std::string(tag) + "\n"; }

}  // namespace

StateWriter::StateWriter(std::string_view tag) : out_(header(tag)) {}

void StateWriter::put(const nlohmann::json& j) {
  const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(j);
  put(static_cast<std::uint64_t>(cbor.size()));
  raw(cbor.data(), cbor.size());
}

// A scenario as its name, file and overrides, and the value of every setting (what a
// scenario file can say): read back, each setting is set again on the defaults.
void StateWriter::put(const io::Scenario& s) {
  (*this)(s.name, s.source, s.overrides);
  put(static_cast<std::uint64_t>(io::settings().size()));
  for (const io::Setting& st : io::settings()) (*this)(std::string(st.name), st.get(s));
}

StateReader::StateReader(const py::bytes& state, std::string_view tag) : in_(state), tag_(tag) {
  const std::string want = header(tag);
  if (in_.compare(0, want.size(), want) != 0) {
    const std::string held = in_.substr(0, std::min(in_.find('\n'), std::size_t{80}));
    throw io::ScenarioError("a pickled " + std::string(tag) + " of '" + held + "': allowed is one of softpinch " +
                            SOFTPINCH_VERSION + " (pickle it again with this version)");
  }
  at_ = want.size();
}

void StateReader::raw(void* p, std::size_t n) {
  if (in_.size() - at_ < n) corrupt();
  std::memcpy(p, in_.data() + at_, n);
  at_ += n;
}

std::size_t StateReader::count() {
  std::uint64_t n = 0;
  take(n);
  if (n > in_.size() - at_) corrupt();  // every item takes at least a byte
  return static_cast<std::size_t>(n);
}

void StateReader::take(std::string& s) {
  const std::size_t n = count();
  s.assign(in_, at_, n);
  at_ += n;
}

void StateReader::take(nlohmann::json& j) {
  const std::size_t n = count();
  j = nlohmann::json::from_cbor(in_.begin() + static_cast<std::ptrdiff_t>(at_),
                                in_.begin() + static_cast<std::ptrdiff_t>(at_ + n));
  at_ += n;
}

void StateReader::take(io::Scenario& s) {
  s = io::Scenario{};
  (*this)(s.name, s.source, s.overrides);
  const std::size_t n = count();
  for (std::size_t k = 0; k < n; ++k) {
    std::string name;
    io::SettingValue value;
    (*this)(name, value);
    const io::Setting* st = io::find_setting(name);
    if (!st) corrupt();
    st->set(s, value);
  }
}

void StateReader::finish() const {
  if (at_ != in_.size()) corrupt();
}

void StateReader::corrupt() const {
  throw io::ScenarioError("a pickled " + tag_ + " that is cut short or damaged: allowed is the state it was pickled with");
}

}  // namespace softpinch::python
