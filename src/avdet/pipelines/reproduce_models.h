// The reference models of the main job (`avdet reproduce`, in
// avdet::models): on the synthetic dataset, every model the paper's tables
// and Fig. 4 need, trained in memory from inputs loaded once, several at a
// time:
//   Table I    teachers (pipelines/models.h's defaults: 40 epochs) on the
//              heuristic's pairs with 1, 2, 4 and 6 microphones
//              (models::ChannelsForCount), and the 6-channel Oracle on
//              labels.txt's labels for every training frame
//              (kOracleEpochs: about as many steps as the others' 40);
//   Table II   students (60 epochs; the RGB image student 30) with 1, 2, 4
//              and 6 microphones and on the image, all on the 6-channel
//              teacher's boxes of every training frame;
//   Fig. 4     6-channel teachers trained and tested at each SNR of
//              request.snr_db (heuristic labels on the noisy audio too);
//              the clean point is the 6-channel teacher above.
// With request.quick only the 6-channel teacher and student. The
// spectrograms are computed from the recordings (the values of the
// published snippets, models/pairs.h), so the dataset needs no
// `avdet spectrograms`. Each model trains on one libtorch thread, with the
// request's seed; request.threads models train at once, so the figures do
// not depend on the thread count. Epochs: request.epochs (ModelEpochs'
// defaults: teachers 40, the Oracle 12, students 60 (30 with quick), the
// RGB student 30).
// Written into request.out:
//   <id>.pt                       each model file (ids: teacher-6ch,
//                                 teacher-6ch-oracle, teacher-6ch-snr40,
//                                 student-6ch, student-rgb, ...)
//   heatmaps/<id>/<scene>/<stem>.npy   each teacher's heatmaps of the test images
//   <id>.boxes.json               the Fig. 4 teachers' boxes of the test images
//   teacher-6ch.train_boxes.json  the students' targets
//   <id>.results.json             each student's COCO results
#pragma once

#include <functional>
#include <string>

#include "avdet/pipelines/reproduce.h"

namespace avdet {

// Trains, predicts and writes; `progress` (may be empty; called from one
// thread at a time) receives a line per model started and finished. Throws
// InputError for a dataset it cannot read, std::invalid_argument for an
// invalid request.
ModelStageResult RunReproduceModels(const ModelStageRequest& request,
                                    const std::function<void(const std::string&)>& progress = {});

}  // namespace avdet
