// Scores a COCO ground truth against itself through the installed library.
#include <cstdio>

#include "avdet/io/coco_reader.h"
#include "avdet/metrics/evaluation.h"

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const avdet::GroundTruthSet gt = avdet::ReadCocoGroundTruth(argv[1]);
  const avdet::PredictionSet preds = avdet::ReadCocoResults(argv[2], gt);
  const avdet::EvaluationResult r = avdet::Evaluate(preds, gt, {avdet::FullSplit()}, avdet::EvaluationOptions{});
  std::printf("AP@0.1 %.6f over %zu images\n", r.splits[0].ap[0].ap.value_or(-1), gt.NumImages());
  return 0;
}
