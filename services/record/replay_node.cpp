#include "replay_node.hpp"

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "pitsense/config/config.hpp"
#include "pitsense/io/signals.hpp"
#include "pitsense/mcap/mcap.hpp"

namespace pitsense::record {

Result<ReplayConfig> load_replay_config(const std::string& file,
                                        const std::vector<std::string>& args) {
  auto doc = config::load_file(file);
  if (!doc.ok()) return doc.error();
  config::Reader reader(doc.value());
  auto root = reader.root();
  ReplayConfig c;
  (void)root.get_string_list("lidars");  // read by pitsense-record
  if (root.has("machines")) (void)root.get_string_list("machines");
  (void)root.get<double>("progress_period_s");
  {
    auto m = root.child("mcap");
    (void)m.get<double>("chunk_size_bytes");
    (void)m.get<int>("zstd_level");
    (void)m.get_enum("message_encoding", {"cdr", "protobuf"});  // replay plays cdr channels
    m.finish();
  }
  {
    auto r = root.child("replay");
    c.wait_for_subscribers_s = r.get<double>("wait_for_subscribers_s", {0, 600});
    c.linger_s = r.get<double>("linger_s", {0, 600});
    r.finish();
  }
  root.finish();
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--rate" && i + 1 < args.size()) {
      const std::string v = args[++i];
      if (v == "max") {
        c.rate = 0;
      } else {
        char* end = nullptr;
        c.rate = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(c.rate > 0) || c.rate > 1e6)
          reader.add_error("(arguments)",
                           "--rate '" + v + "' (allowed: a number in (0, 1e6] or 'max')");
      }
    } else if (a == "--topics" && i + 1 < args.size()) {
      std::stringstream ss(args[++i]);
      for (std::string t; std::getline(ss, t, ',');) {
        if (!t.empty()) c.topics.insert(t);
      }
    } else if (!a.empty() && a[0] != '-' && c.file.empty()) {
      c.file = a;
    } else {
      reader.add_error("(arguments)", "unknown argument '" + a +
                                          "' (allowed: FILE.mcap, --rate R|max, --topics /a,/b)");
    }
  }
  if (c.file.empty()) reader.add_error("(arguments)", "the MCAP file to replay is required");
  if (!reader.ok()) return reader.as_error();
  return c;
}

ReplayNode::ReplayNode(ReplayConfig cfg, std::shared_ptr<bus::Participant> bus)
    : cfg_(std::move(cfg)), bus_(std::move(bus)) {}

namespace {
/// The replayed file as an mcap::Source (the indexed reader's summary: channels up front).
class FileSource : public mcap::Source {
 public:
  explicit FileSource(const std::string& path) : f_(path, std::ios::binary) {
    f_.seekg(0, std::ios::end);
    size_ = f_ ? static_cast<uint64_t>(f_.tellg()) : 0;
  }
  uint64_t size() const override { return size_; }
  Status read(uint64_t offset, std::span<uint8_t> out) override {
    if (offset > size_ || out.size() > size_ - offset) {
      return make_error("bad_mcap", "read past the end of the file",
                        "byte " + std::to_string(offset));
    }
    f_.seekg(static_cast<std::streamoff>(offset));
    f_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(out.size()));
    if (!f_) return make_error("replay_read", "read error", "byte " + std::to_string(offset));
    return Ok{};
  }

 private:
  std::ifstream f_;
  uint64_t size_ = 0;
};
}  // namespace

Status ReplayNode::open_channel(uint16_t id, const std::string& topic, const std::string& encoding,
                                const std::string& type) {
  if (pubs_.count(id) || skipped_.count(id)) return Ok{};
  if (!cfg_.topics.empty() && !cfg_.topics.count(topic)) {
    skipped_[id] = "not in --topics";
    return Ok{};
  }
  if (encoding != "cdr" || !supported_type(type)) {
    skipped_[id] = "unsupported (" + encoding + ", " + type + ")";
    std::cerr << "pitsense-replay: skipping " << topic << ": " << skipped_[id] << "\n";
    return Ok{};
  }
  // A file recorded without a machine namespace replays under this host's (PITSENSE_MACHINE);
  // a fleet file's /<machine>/pitsense/... channels keep their names.
  const std::string name = bus_->names().qualify(topic);
  auto p = advertise_cdr(*bus_, Topic{name, type, qos_for(name, type)});
  if (!p.ok()) return p.error();
  pubs_[id] = std::move(p.value());
  return Ok{};
}

void ReplayNode::wait_for_readers() {
  using Clock = std::chrono::steady_clock;
  const auto until = Clock::now() + std::chrono::duration<double>(cfg_.wait_for_subscribers_s);
  while (Clock::now() < until && !io::shutdown_requested()) {
    bool all = true;
    for (const auto& [id, p] : pubs_) all = all && p->matched_readers() > 0;
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

Status ReplayNode::start() {
  std::ifstream f(cfg_.file, std::ios::binary);
  if (!f) return make_error("replay_open", "cannot open '" + cfg_.file + "'", cfg_.file);
  return Ok{};
}

void ReplayNode::run() {
  using Clock = std::chrono::steady_clock;
  {
    // Every channel of the summary up front, so each topic's readers can match before the
    // first message. A file without a readable summary (e.g. truncated) is streamed anyway:
    // its channels are advertised as they are met, and the stream reports the damage.
    FileSource src(cfg_.file);
    auto ir = mcap::IndexedReader::open(src);
    if (ir.ok()) {
      for (const auto& [id, ch] : ir->summary().channels) {
        const auto& sc = ir->summary().schemas;
        auto st = open_channel(id, ch.topic, ch.message_encoding,
                               sc.count(ch.schema_id) ? sc.at(ch.schema_id).name : "");
        if (!st.ok()) {
          std::cerr << "pitsense-replay: " << st.error().to_string() << "\n";
          failed_ = true;
          return;
        }
      }
    }
  }
  std::ifstream f(cfg_.file, std::ios::binary);
  mcap::StreamReader reader;
  std::vector<uint8_t> block(1 << 20);
  bool eof = false, started = false;
  uint64_t t0 = 0;
  Clock::time_point w0;
  auto report = [&](const Error& e) {
    std::cerr << "pitsense-replay: " << cfg_.file << ": " << e.message << "\n";
    failed_ = true;
  };
  while (!io::shutdown_requested()) {
    auto ev = reader.next();
    if (!ev.ok()) {
      report(ev.error());
      return;
    }
    if (!ev.value()) {
      if (eof) {
        if (auto st = reader.finish(); !st.ok()) report(st.error());
        break;
      }
      f.read(reinterpret_cast<char*>(block.data()), static_cast<std::streamsize>(block.size()));
      const auto n = static_cast<size_t>(f.gcount());
      if (n == 0) eof = true;
      reader.push({block.data(), n});
      continue;
    }
    const auto& e = *ev.value();
    using K = mcap::StreamReader::Event::Kind;
    if (e.kind == K::kEnd) break;
    if (e.kind == K::kChannel) {
      const auto& ch = e.channel;
      const auto& schemas = reader.schemas();
      auto st = open_channel(ch.id, ch.topic, ch.message_encoding,
                             schemas.count(ch.schema_id) ? schemas.at(ch.schema_id).name : "");
      if (!st.ok()) {
        report(st.error());
        return;
      }
      continue;
    }
    if (e.kind != K::kMessage) continue;
    auto it = pubs_.find(e.message.channel_id);
    if (it == pubs_.end()) {
      ++filtered_;
      continue;
    }
    if (!started) {
      wait_for_readers();  // bounded
      started = true;
      t0 = e.message.log_time;
      w0 = Clock::now();
    }
    if (cfg_.rate > 0 && e.message.log_time > t0) {
      const auto due = w0 + std::chrono::nanoseconds(static_cast<int64_t>(
                                static_cast<double>(e.message.log_time - t0) / cfg_.rate));
      while (Clock::now() < due && !io::shutdown_requested()) {
        std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(100)));
      }
    }
    if (auto st = it->second->publish(e.message.data); st.ok()) {
      ++published_;
    } else {
      ++publish_errors_;
      std::cerr << "pitsense-replay: message on channel " << e.message.channel_id
                << " (chunk at byte " << e.offset << ") not published: " << st.error().message
                << "\n";
    }
  }
  // Reliable writers keep their history for matched readers; stay a moment so it is delivered.
  const auto until = Clock::now() + std::chrono::duration<double>(cfg_.linger_s);
  while (Clock::now() < until && !io::shutdown_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string ReplayNode::describe() const {
  return "published " + std::to_string(published_) + " messages on " +
         std::to_string(pubs_.size()) + " topics, filtered " + std::to_string(filtered_) +
         ", publish errors " + std::to_string(publish_errors_) + (failed_ ? ", FAILED" : "");
}

}  // namespace pitsense::record
