// SPDX-License-Identifier: Apache-2.0
// An empty program: a floor's library linked whole beside the floors below it (tests/CMakeLists.txt).
int main() { return 0; }
