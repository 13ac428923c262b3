#include "protocol/keys.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fogbot::protocol {
namespace {

void ensure_sodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialise");
}

std::string hex(const Key& key) {
  std::array<char, kKeyBytes * 2 + 1> out{};
  sodium_bin2hex(out.data(), out.size(), key.bytes.data(), key.bytes.size());
  std::string text(out.data());
  sodium_memzero(out.data(), out.size());
  return text;
}

}  // namespace

Key::~Key() { sodium_memzero(bytes.data(), bytes.size()); }

Key generate_key() {
  ensure_sodium();
  Key key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  return key;
}

const char* to_string(PeerRole role) {
  switch (role) {
    case PeerRole::robot: return "robot";
    case PeerRole::operator_console: return "operator";
    case PeerRole::server: return "server";
    case PeerRole::low_level: return "low-level";
  }
  return "unknown";
}

std::optional<PeerRole> parse_role(const std::string& text) {
  if (text == "robot") return PeerRole::robot;
  if (text == "operator") return PeerRole::operator_console;
  if (text == "server") return PeerRole::server;
  if (text == "low-level") return PeerRole::low_level;
  return std::nullopt;
}

void write_key_file(const std::filesystem::path& path, const KeyFile& file, bool overwrite) {
  if (!overwrite && std::filesystem::exists(path)) {
    throw std::runtime_error("key file " + path.string() + " exists; refusing to overwrite it");
  }
  std::ostringstream text;
  text << "# fogbot pre-shared key: keep it secret, mode 0600\n"
       << "id " << file.id << "\nrole " << to_string(file.role) << "\nkey " << hex(file.key) << "\n";
  const std::string body = text.str();
  // Create with 0600 from the start, so the key is never readable by others even for a moment.
  const auto tmp = path.string() + ".tmp";
  const mode_t old_mask = umask(077);
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << body;
    if (!out) {
      umask(old_mask);
      throw std::runtime_error("cannot write key file " + tmp);
    }
  }
  umask(old_mask);
  std::filesystem::permissions(tmp, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write,
                               std::filesystem::perm_options::replace);
  std::filesystem::rename(tmp, path);
}

KeyFile parse_key_file(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool have_id = false, have_role = false, have_key = false;
  KeyFile file;
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument(origin + ":" + std::to_string(line_no) + ": " + why);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name, value, extra;
    fields >> name >> value;
    if (value.empty() || (fields >> extra)) fail("expected 'NAME VALUE'");
    if (name == "id") {
      std::size_t used = 0;
      unsigned long id = 0;
      try {
        id = std::stoul(value, &used);
      } catch (const std::exception&) {
        fail("id is not a number");
      }
      if (used != value.size() || id == 0 || id > 0xFFFFFFFFul) fail("id must be 1..4294967295");
      file.id = static_cast<std::uint32_t>(id);
      have_id = true;
    } else if (name == "role") {
      auto role = parse_role(value);
      if (!role) fail("role must be robot, operator, server or low-level");
      file.role = *role;
      have_role = true;
    } else if (name == "key") {
      std::size_t bin_len = 0;
      if (value.size() != kKeyBytes * 2 ||
          sodium_hex2bin(file.key.bytes.data(), file.key.bytes.size(), value.c_str(), value.size(),
                         nullptr, &bin_len, nullptr) != 0 ||
          bin_len != kKeyBytes) {
        fail("key must be 64 hexadecimal digits");  // the value itself is never echoed
      }
      have_key = true;
    } else {
      fail("unknown field '" + name + "'");
    }
  }
  line_no = 0;
  if (!have_id) fail("missing 'id'");
  if (!have_role) fail("missing 'role'");
  if (!have_key) fail("missing 'key'");
  return file;
}

KeyFile read_key_file(const std::filesystem::path& path) {
  ensure_sodium();
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) throw std::runtime_error("cannot read key file " + path.string());
  if ((info.st_mode & 077) != 0) {
    std::ostringstream why;
    why << "key file " << path.string() << " is readable by group or others (mode 0" << std::oct
        << (info.st_mode & 0777) << "); chmod 600 it";
    throw std::runtime_error(why.str());
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read key file " + path.string());
  try {
    return parse_key_file(text.str(), path.string());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

void Keyring::add(std::uint32_t id, PeerRole role, const Key& key) {
  if (!entries_.emplace(id, Entry{role, key}).second) {
    throw std::runtime_error("two keys for peer id " + std::to_string(id));
  }
}

const Key* Keyring::find(std::uint32_t id) const {
  auto it = entries_.find(id);
  return it == entries_.end() ? nullptr : &it->second.key;
}

std::vector<std::uint32_t> Keyring::ids_of(PeerRole role) const {
  std::vector<std::uint32_t> ids;
  for (const auto& [id, entry] : entries_) {
    if (entry.role == role) ids.push_back(id);
  }
  return ids;
}

std::optional<PeerRole> Keyring::role_of(std::uint32_t id) const {
  auto it = entries_.find(id);
  if (it == entries_.end()) return std::nullopt;
  return it->second.role;
}

Keyring Keyring::load_directory(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw std::runtime_error("key directory " + dir.string() + " not found");
  Keyring ring;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".key") continue;
    KeyFile file = read_key_file(entry.path());
    try {
      ring.add(file.id, file.role, file.key);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string(e.what()) + " (in " + entry.path().string() + ")");
    }
  }
  return ring;
}

}  // namespace fogbot::protocol
