// render/avatar_feed.cpp — the latest-wins mailbox between the tracker and the avatar window.
#include "render/avatar_feed.hpp"

#include <utility>

namespace mother::render {

void AvatarFeed::push(AvatarUpdate* u) {
  // Only a swap under the lock: the consumer holds the same lock for a swap too, so the
  // producer never waits for drawing or decoding.
  std::lock_guard<std::mutex> lock(mu_);
  if (full_) ++overwritten_;
  std::swap(slot_, *u);
  full_ = true;
  ++pushed_;
}

void AvatarFeed::push_copy(const AvatarUpdate& u) {
  AvatarUpdate copy = u;
  push(&copy);
}

bool AvatarFeed::take(AvatarUpdate* out) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!full_) return false;
  std::swap(slot_, *out);
  full_ = false;
  ++taken_;
  return true;
}

void AvatarFeed::close() {
  std::lock_guard<std::mutex> lock(mu_);
  closed_ = true;
}

bool AvatarFeed::closed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return closed_;
}

bool AvatarFeed::pending() const {
  std::lock_guard<std::mutex> lock(mu_);
  return full_;
}

uint64_t AvatarFeed::pushed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return pushed_;
}

uint64_t AvatarFeed::taken() const {
  std::lock_guard<std::mutex> lock(mu_);
  return taken_;
}

uint64_t AvatarFeed::overwritten() const {
  std::lock_guard<std::mutex> lock(mu_);
  return overwritten_;
}

}  // namespace mother::render
