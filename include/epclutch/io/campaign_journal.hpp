// SPDX-License-Identifier: Apache-2.0
#pragma once
//! A campaign's journal: every finished row appended, one JSON line each, and flushed as it is
//! made, beside the output folder (.NAME.journal). A campaign killed (kill -9, the OOM killer, a
//! crash) loses nothing it finished: `--resume` continues from the journal, dropping a last line
//! cut short. The first line names the campaign by its fingerprint; a journal of another campaign
//! is refused. The journal goes once the campaign's folder is written.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "epclutch/io/runs_csv.hpp"

namespace epclutch::io {

class CampaignJournal {
 public:
  //! The journal of output folder `out`.
  static std::filesystem::path path_of(const std::filesystem::path& out);
  //! The rows the journal at `path` holds for campaign `c` (fingerprint `fingerprint`); a last line
  //! cut short is dropped. InputError naming the journal (and line) where it is another campaign's
  //! or a line other than the last is not a row of this campaign.
  static std::vector<CampaignRow> read(const Campaign& c, const std::string& fingerprint, const std::filesystem::path& path);

  //! Starts the journal at `path` (replacing what is there) with its header line and `rows`, the
  //! rows a resumed campaign has already (its folder's and its old journal's, read by the caller).
  CampaignJournal(const Campaign& c, const std::string& fingerprint, std::filesystem::path path, const std::vector<CampaignRow>& rows);
  CampaignJournal(const CampaignJournal&) = delete;
  CampaignJournal& operator=(const CampaignJournal&) = delete;
  ~CampaignJournal();
  //! The row appended and flushed (SimulationFailure where the disk refuses it).
  void append(const CampaignRow& r);
  //! The campaign is written: the journal is closed and removed.
  void remove();

 private:
  const Campaign& c_;
  std::filesystem::path path_;
  std::FILE* f_ = nullptr;
};

}  // namespace epclutch::io
