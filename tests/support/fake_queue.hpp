// What the fake ports of the core tests hand out: the messages a test queued, first in first out,
// as a DDS reader's take() does.
#pragma once

#include <deque>

namespace pam::testing_support {

template <class T>
bool take_front(std::deque<T>& q, T& out) {
  if (q.empty()) return false;
  out = q.front();
  q.pop_front();
  return true;
}

}  // namespace pam::testing_support
