// SPDX-License-Identifier: Apache-2.0
#pragma once
// epclutch._core.Campaign (module.cpp), shared with the tuning's binding (tune.cpp): a campaign
// read and checked whose tasks run anywhere, its rows as plain picklable tuples.
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "epclutch/app/campaign.hpp"

namespace epclutch::python {

//! A campaign row as a plain tuple (picklable, what an executor's task returns):
//! (config, run, seed, values, metrics as (name, value) pairs, status, reason).
using RowTuple = std::tuple<int, long, std::uint64_t, std::vector<std::vector<double>>, std::vector<std::pair<std::string, double>>,
                            std::string, std::string>;
RowTuple row_tuple(app::CampaignRow r);
std::vector<app::CampaignRow> rows_of(std::vector<RowTuple> v);

//! A campaign, read and checked, that runs its tasks: shared by copies (pickled to the workers
//! as its texts and the calibration made here, so that a worker repeats neither; a tune
//! candidate's campaign with its configuration and sets).
struct PyCampaign {
  std::shared_ptr<const app::CampaignRunner> runner;
};

//! Python's main thread (the importing one): only it sees signals.
extern std::thread::id g_main_thread;

}  // namespace epclutch::python
