// The audio student's network in libtorch (Sec. III-C; internal: included
// by models/*.cc and the tests only). The paper adapts EfficientDet; this
// reference is a small single-stage, anchor-free detector on a grid:
//
//   encoder: K x F x T stacked spectrograms (or, with the image input,
//            3 x H x W) ->
//     conv 3x3, 32, stride 2, pad 1, ReLU ->
//     conv 3x3, 64, stride 2, pad 1, ReLU ->
//     conv 3x3, 128, stride 2, pad 1, ReLU ->
//     then one of two heads:
//   flat (the audio's):   adaptive average pool to 4 x 8, flatten (4096),
//                         linear 4096 -> 256, ReLU, linear 256 -> G_h x G_w x 5
//   spatial (the image's): adaptive average pool to G_h x G_w, then per cell
//                         conv 1x1 128 -> 64, ReLU, conv 1x1 64 -> 5
//
// The head's output is a grid of G_h x G_w cells over the image (4 x 12 by
// default: 100 x 100 pixels of a 1200 x 400 frame). Per cell: an objectness
// logit o and four box logits; the box is
//   centre x = (column + sigmoid(t_x)) / G_w, centre y = (row + sigmoid(t_y)) / G_h,
//   width = sigmoid(t_w), height = sigmoid(t_h)   (fractions of the image).
// The audio carries no image layout, so the encoder's map is flattened
// into the flat head, which places the boxes: the direction a sound arrives
// from becomes a cell. An image has the layout already: the spatial head
// keeps each cell's features where they are, with the same weights for
// every cell (a vehicle looks the same in every column), where the flat
// head would have to learn each cell's own weights from the vehicles that
// crossed it (docs/models.md, "Students that learn their teacher").
//
// Loss (per batch): the focal loss (Lin et al., gamma = 2, alpha = 0.25)
// of every cell's objectness against its target, summed and divided by the
// number of cells that hold a box's centre (at least 1), plus the mean L1
// distance of the four box values to their targets at those cells.
#pragma once

#include <torch/torch.h>

namespace avdet::models {

struct StudentNetImpl : torch::nn::Module {
  StudentNetImpl(int in_channels, int grid_rows, int grid_cols, bool spatial_head = false);

  // N x G_h x G_w x 5 (objectness logit, then t_x, t_y, t_w, t_h).
  torch::Tensor forward(const torch::Tensor& inputs);

  // The objectness logits' offsets (one per cell of the flat head, one for
  // the spatial head's every cell): calibration subtracts from them.
  torch::Tensor ObjectnessBias();

  int grid_rows, grid_cols;
  bool spatial;
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::AdaptiveAvgPool2d pool{nullptr};
  torch::nn::Linear hidden{nullptr}, out{nullptr};       // flat head
  torch::nn::Conv2d cell_hidden{nullptr}, cell_out{nullptr};  // spatial head
};
TORCH_MODULE(StudentNet);

// The focal loss of logits against 0/1 targets, summed (gamma, alpha as above).
torch::Tensor FocalLoss(const torch::Tensor& logits, const torch::Tensor& targets, double gamma = 2.0,
                        double alpha = 0.25);

// The batch loss above: `output` N x G_h x G_w x 5, `objectness` N x G_h x
// G_w (0/1), `boxes` N x G_h x G_w x 4 (targets of the four sigmoids; read
// where objectness is 1).
torch::Tensor StudentLoss(const torch::Tensor& output, const torch::Tensor& objectness, const torch::Tensor& boxes);

}  // namespace avdet::models
