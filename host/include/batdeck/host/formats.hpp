// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Umbrella header of batdeck's host-side recording formats (host only: std::string,
/// std::vector, iostreams). Never included by the firmware-safe batdeck/batdeck.hpp.
///
///   - amplitude_csv.hpp  AmplitudeCsvReader, write_amplitude_csv_row
///   - iq_csv.hpp         IqCsvReader, write_iq_csv_row
///   - sample_csv.hpp     SampleCsvReader (the one class behind both CSV readers)
///   - batdeck_log.hpp    LogHeader, BatdeckLogReader, BatdeckLogWriter
///   - recording.hpp      RecordingFormat, RecordingReader (any of the three, with truth)
///   - truth_csv.hpp      TruthCsvReader, truth_csv_path (the ground truth beside a CSV)
///   - truth_score.hpp    TruthScore (first detections against the truth)
///   - text_reader.hpp    TextReader (open, error and name of the readers above)
///   - frame.hpp          Frame, SampleKind;  parse_error.hpp  ParseError, ReaderOptions

#include "batdeck/host/amplitude_csv.hpp"
#include "batdeck/host/batdeck_log.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/iq_csv.hpp"
#include "batdeck/host/parse_error.hpp"
#include "batdeck/host/recording.hpp"
#include "batdeck/host/truth_csv.hpp"
#include "batdeck/host/truth_score.hpp"
