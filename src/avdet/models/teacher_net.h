// AV-Det's networks in libtorch (Sec. III-A); included by models/*.cc and
// the tests only, so that no public header pulls libtorch in.
//
//   T_I (image encoder): 3 x H x W ->
//     conv 3x3, 32, stride 2, pad 1, ReLU ->
//     conv 3x3, 64, stride 2, pad 1, ReLU ->
//     conv 3x3, C,  stride 2, pad 1          (no activation: an embedding)
//     = C x ceil(H / 8) x ceil(W / 8) (150 x 50 input: 19 x 7 cells);
//     the padding repeats the edge pixels (replicate), so that no cell can
//     tell it lies on the image's border: with zeros, a stride-2 layer pads
//     the top row and the left column only, and the teacher learned to
//     light the sky's cells over the top edge (and the top-left corner) from
//     the audio alone, a position cue that no vehicle carries (docs/models.md,
//     "Boxes that fit"). Model files written before this read with zeros.
//   T_A (audio encoder): K x F x T stacked spectrograms ->
//     conv 3x3, 32, stride 2, pad 1, ReLU ->
//     conv 3x3, 64, stride 2, pad 1, ReLU ->
//     mean over F and T -> linear 64 -> C
//   distance: D_mn = || T_I(I)_mn - T_A(A) ||^2 (the paper's H_mn, eq. 1),
//             of the two vectors scaled to unit length (as AVE-Net's
//             embeddings are), so that D lies in [0, 4];
//   logit:    z_mn = b - exp(g) * D_mn, learned scalars b (initially 2)
//             and g (initially 0), so the scale exp(g) stays positive;
//   heatmap:  P_mn = sigmoid(z_mn), a probability that falls as the
//             distance grows (a learned sigmoid of the negated distance, as
//             Arandjelovic and Zisserman calibrate theirs); initially 0.5
//             at D = 2, the distance of orthogonal vectors.
// Loss (eq. 2): -1 / (|B+| + |B-|) [sum_B+ log max P + sum_B- log(1 - max P)];
// since sigmoid is increasing, max P = sigmoid(max z), so the loss is the
// binary cross-entropy with logits of max_mn z against the pair's label,
// computed stably.
#pragma once

#include <torch/torch.h>

namespace avdet::models {

struct TeacherNetImpl : torch::nn::Module {
  // `replicate_padding`: the image encoder's padding (above); false: zeros.
  TeacherNetImpl(int audio_channels, int embedding, bool replicate_padding = true);

  // Distances D: N x h x w, from images N x 3 x H x W and spectra
  // N x K x F x T.
  torch::Tensor Distances(const torch::Tensor& images, const torch::Tensor& spectra);
  // The image features N x C x h x w and the audio vectors N x C.
  torch::Tensor ImageFeatures(const torch::Tensor& images);
  torch::Tensor AudioFeatures(const torch::Tensor& spectra);
  // Logits z: N x h x w.
  torch::Tensor Logits(const torch::Tensor& images, const torch::Tensor& spectra);
  // z from D.
  torch::Tensor LogitsFromDistances(const torch::Tensor& distances);

  torch::nn::Conv2d image1{nullptr}, image2{nullptr}, image3{nullptr};
  torch::nn::Conv2d audio1{nullptr}, audio2{nullptr};
  torch::nn::Linear audio_out{nullptr};
  torch::Tensor bias, log_scale;
};
TORCH_MODULE(TeacherNet);

// Eq. (2) on logits N x h x w and labels N (1 Positive, 0 Negative).
torch::Tensor TeacherLoss(const torch::Tensor& logits, const torch::Tensor& labels);

}  // namespace avdet::models
