#include "speech/frontend.hpp"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>

namespace mother::speech {

bool FrontEndOptions::check(std::string* why) const {
  if (voice.empty()) return *why = "voice is empty", false;
  if (rate_wpm < 80 || rate_wpm > 450) return *why = "rate_wpm must be in [80, 450]", false;
  if (!(lead_s >= 0 && lead_s <= 5 && tail_s >= 0 && tail_s <= 5))
    return *why = "lead_s and tail_s must be in [0, 5] s", false;
  if (!(min_pause_s >= 0 && min_pause_s <= 1)) return *why = "min_pause_s must be in [0, 1]", false;
  return true;
}

std::string phone_category(const std::string& raw) {
  static const std::map<std::string, std::string> table = {
      {"a", "a"},  {"A", "a"},  {"E", "E"},  {"e", "e"}, {"i", "i"}, {"W", "W"},  {"Y", "Y"},
      {"y", "y"},  {"O", "O"},  {"o", "o"},  {"u", "u"}, {"@", "W"}, {"@-", "W"}, {"A~", "a"},
      {"E~", "E"}, {"O~", "o"}, {"W~", "W"}, {"j", "i"}, {"w", "u"}, {"H", "y"},  {"p", "p"},
      {"b", "p"},  {"m", "p"},  {"t", "t"},  {"d", "t"}, {"n", "t"}, {"k", "k"},  {"g", "k"},
      {"N", "k"},  {"n^", "k"}, {"f", "f"},  {"v", "f"}, {"s", "s"}, {"z", "s"},  {"S", "S"},
      {"Z", "S"},  {"r", "r"},  {"R", "r"},  {"x", "r"}, {"h", "r"}, {"l", "l"}};
  if (raw.empty()) return "";
  if (raw[0] == '_' || raw[0] == ';') return "_";
  std::string s;
  for (char ch : raw)
    if (ch != '\'' && ch != ',' && ch != ':') s += ch;
  auto it = table.find(s);
  if (it != table.end()) return it->second;
  // Variants such as "r/" or "a#": try the longest known prefix.
  for (size_t n = s.size(); n-- > 1;) {
    it = table.find(s.substr(0, n));
    if (it != table.end()) return it->second;
  }
  return "";
}

namespace {

std::mutex g_mutex;
int g_rate = 0;  // sample rate once initialised

struct Collect {
  std::vector<int16_t> samples;
  std::vector<std::pair<std::string, int>> events;  // name, ms
  std::vector<int> text_pos;
  std::function<void(double)> progress;
  size_t text_len = 1;
};
Collect* g_collect = nullptr;

int callback(short* wav, int n, espeak_EVENT* ev) {
  if (!g_collect) return 1;
  if (wav && n > 0) g_collect->samples.insert(g_collect->samples.end(), wav, wav + n);
  for (; ev && ev->type != espeakEVENT_LIST_TERMINATED; ++ev) {
    if (ev->type == espeakEVENT_PHONEME) {
      char b[9] = {0};
      std::memcpy(b, ev->id.string, 8);
      g_collect->events.push_back({b, ev->audio_position});
    } else if (ev->type == espeakEVENT_WORD && g_collect->progress) {
      g_collect->progress(std::min(1.0, double(ev->text_position) / g_collect->text_len));
    }
  }
  return 0;
}

// Centre of the silent closure before sample `burst` (s from the start of `x`), or burst − 30 ms.
double closure_centre(const std::vector<int16_t>& x, int rate, size_t burst, double loud) {
  const size_t w = std::max(1, rate / 200);  // 5 ms
  auto rms = [&](size_t end) {
    double e = 0;
    for (size_t i = end - w; i < end; ++i) e += double(x[i]) * x[i];
    return std::sqrt(e / w);
  };
  const double quiet = 0.1 * loud;
  size_t end = std::min(burst, x.size());
  size_t first_silent = 0, last_silent = 0;
  bool found = false;
  for (size_t k = 0; k < 40 && end >= w; ++k, end -= w) {  // 200 ms back
    const bool silent = rms(end) < quiet;
    if (silent && !found) found = true, last_silent = end;
    if (silent) first_silent = end - w;
    if (!silent && found) break;
  }
  if (!found || last_silent - first_silent < w * 2) return (double(burst) / rate) - 0.03;
  return 0.5 * (first_silent + last_silent) / rate;
}

base::Status bad(const std::string& m) {
  return base::Status::Error(base::Status::kBadInput, m);
}

}  // namespace

base::Status synthesize(const std::string& text, const FrontEndOptions& o, Utterance* out,
                           const std::function<void(double)>& progress) {
  std::string why;
  if (!o.check(&why)) return bad("front end options: " + why);
  bool blank = true;
  for (char ch : text)
    if (!std::isspace(static_cast<unsigned char>(ch))) blank = false;
  if (blank) return bad("the text is empty: nothing to say");
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_rate <= 0) {
    g_rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                               espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
    if (g_rate <= 0) {
      g_rate = 0;
      return base::Status::Error(ENOENT,
                                    "espeak-ng: initialisation failed (espeak-ng-data "
                                    "not installed?)");
    }
    espeak_SetSynthCallback(callback);
  }
  if (espeak_SetVoiceByName(o.voice.c_str()) != EE_OK)
    return bad("espeak-ng: unknown voice '" + o.voice + "' (try `espeak-ng --voices`; French: fr)");
  espeak_SetParameter(espeakRATE, o.rate_wpm, 0);
  Collect c;
  c.progress = progress;
  c.text_len = std::max<size_t>(1, text.size());
  g_collect = &c;
  const espeak_ERROR e = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                      espeakCHARS_UTF8, nullptr, nullptr);
  espeak_Synchronize();
  g_collect = nullptr;
  if (e != EE_OK) return base::Status::Error(EIO, "espeak-ng: synthesis failed");
  if (progress) progress(1.0);

  Utterance u;
  u.sample_rate = g_rate;
  const int lead = int(o.lead_s * g_rate), tail = int(o.tail_s * g_rate);
  u.samples.assign(lead, 0);
  u.samples.insert(u.samples.end(), c.samples.begin(), c.samples.end());
  u.samples.insert(u.samples.end(), tail, 0);
  const double speech_end = o.lead_s + double(c.samples.size()) / g_rate;
  double loud = 0;
  {
    std::vector<double> env;
    const size_t w = std::max(1, g_rate / 200);
    for (size_t i = 0; i + w <= c.samples.size(); i += w) {
      double e = 0;
      for (size_t j = i; j < i + w; ++j) e += double(c.samples[j]) * c.samples[j];
      env.push_back(std::sqrt(e / w));
    }
    if (!env.empty()) {
      std::nth_element(env.begin(), env.begin() + env.size() * 9 / 10, env.end());
      loud = env[env.size() * 9 / 10];
    }
  }
  std::vector<Phone> raw;
  std::string foreign;
  for (const auto& [name, ms] : c.events) {
    if (name.size() >= 3 && name.front() == '(' && name.back() == ')') {
      if (name != "(fr)" && foreign.empty()) foreign = name.substr(1, name.size() - 2);
      continue;
    }
    Phone p;
    p.espeak = name, p.category = phone_category(name), p.start_s = o.lead_s + ms / 1000.0;
    p.landmark_s = p.start_s;
    if (p.category == "p" || p.category == "t" || p.category == "k")
      p.landmark_s = o.lead_s + closure_centre(c.samples, g_rate, size_t(ms) * g_rate / 1000, loud);
    if (p.category.empty()) {
      u.warnings.push_back("phoneme '" + name + "' has no category: merged into its neighbour");
      continue;
    }
    raw.push_back(p);
  }
  if (!foreign.empty() && !o.allow_foreign && o.voice.rfind("fr", 0) == 0)
    return bad("the text is not French: espeak-ng switched to '" + foreign +
               "' to read part of it (write it in French)");
  // Lead pause, phones, tail pause; each phone ends where the next starts.
  std::vector<Phone> ph;
  ph.push_back({"_", "_", 0, o.lead_s, 0});
  for (size_t i = 0; i < raw.size(); ++i) {
    raw[i].end_s = i + 1 < raw.size() ? raw[i + 1].start_s : speech_end;
    if (raw[i].end_s <= raw[i].start_s) continue;  // simultaneous events (e.g. "w" + "a")
    ph.push_back(raw[i]);
  }
  ph.push_back({"_", "_", speech_end, speech_end + o.tail_s, speech_end});
  // Drop short pauses (junctures) into the previous phone; merge consecutive pauses.
  for (const Phone& p : ph) {
    if (p.category == "_" && !u.phones.empty()) {
      const bool prev_pause = u.phones.back().category == "_";
      if (prev_pause || (p.end_s - p.start_s < o.min_pause_s && &p != &ph.back())) {
        u.phones.back().end_s = p.end_s;
        continue;
      }
    }
    if (!u.phones.empty()) u.phones.back().end_s = p.start_s;
    u.phones.push_back(p);
  }
  int speech = 0;
  for (const Phone& p : u.phones) speech += p.category != "_";
  if (speech == 0) return bad("espeak-ng found nothing to pronounce in \"" + text + "\"");
  *out = std::move(u);
  return base::Status::Ok();
}

base::Status write_wav(const std::string& path, const std::vector<int16_t>& s, int rate) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return base::Status::Errno(errno, path);
  auto u32 = [&](uint32_t v) { std::fwrite(&v, 4, 1, f); };
  auto u16 = [&](uint16_t v) { std::fwrite(&v, 2, 1, f); };
  const uint32_t bytes = uint32_t(s.size() * 2);
  std::fwrite("RIFF", 1, 4, f), u32(36 + bytes), std::fwrite("WAVEfmt ", 1, 8, f);
  u32(16), u16(1), u16(1), u32(uint32_t(rate)), u32(uint32_t(rate) * 2), u16(2), u16(16);
  std::fwrite("data", 1, 4, f), u32(bytes);
  const size_t n = std::fwrite(s.data(), 2, s.size(), f);
  const bool ok = n == s.size() && std::fclose(f) == 0;
  if (!ok) return base::Status::Errno(errno ? errno : EIO, path + ": writing the WAV");
  return base::Status::Ok();
}

}  // namespace mother::speech
