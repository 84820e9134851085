#pragma once
// Resizing of arrays whose length changes a little, often (per-pair arrays of a neighbour list at each rebuild).
#include <cstddef>
#include <vector>

namespace auger {

/// Resizes `array` to `size`, growing its capacity with 1/8 headroom when it must grow: an exact-fit
/// reallocation at every small growth copies the array and faults in fresh pages (a 100k bed's per-pair arrays
/// are above glibc's mmap threshold: ~90 ms per rebuild, measured at stop 18). New elements are value-initialised.
template <class T>
void resize_with_headroom(std::vector<T>& array, std::size_t size) {
  if (array.capacity() < size) array.reserve(size + size / 8);
  array.resize(size);
}

}  // namespace auger
