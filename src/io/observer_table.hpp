#pragma once
// The [observer] table's reader, shared by scenarios and `epclutch observe`: internal to io.

#include <string>

#include "epclutch/io/scenario.hpp"
#include "toml_reader.hpp"

namespace epclutch::io::detail {

//! The keys of an [observer] table other than kind; `model` is the default observer-design
//! model, `model_name` receives observer.model where given.
ObserverSettings read_observer_keys(Reader& r, const std::string& kind, plant::PlantParams model, const plant::ValveSetParams& valves,
                                    double sample_period, std::string& model_name);

}  // namespace epclutch::io::detail
