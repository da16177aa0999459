#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Convert ESPNetv2's Cityscapes weights (PyTorch) to ONNX for OpenCV's DNN module, and verify the result.

ESPNetv2 (Mehta, Rastegari, Shapiro, Hajishirzi, CVPR 2019; EdgeNets repository, MIT licence) is not part
of sml. This script imports the network definition, model/segmentation/espnetv2.py and its modules, from an
EdgeNets checkout that the user points to, builds ESPNetv2Segmentation(s, classes=20, dataset='city') as
EdgeNets' test_segmentation.py does, loads the weights strictly, and exports the network with
torch.onnx.export (constant folding on) at one fixed input size.

One part of the network does not export as it is: the pyramid pooling of the decoder (EfficientPyrPool)
calls adaptive_avg_pool2d with output sizes that do not divide the input size (scale 1.5: 72 -> 48; scale
0.1: 48 -> 5), which torch.onnx cannot write. The exported copy of the network replaces each such call by
the same arithmetic written with plain operators: per axis, adaptive average pooling from n to m cells is
periodic with period n/g inputs and m/g outputs (g = gcd(n, m)), so it is a grouped convolution with kernel
and stride n/g giving m/g channels per input channel (each the mean of its window), followed by a grouped
transposed convolution with kernel and stride m/g that lays those channels out side by side. Divisible
sizes become AveragePool. The channel shuffle of EfficientPyrPool (a 5-D reshape and transpose) becomes
Slice + Concat in the shuffled order. The weights are the upstream ones; the check below compares the
ONNX file, run by OpenCV, with the unmodified upstream PyTorch network.

Then it checks the ONNX file the way sml will use it: one preprocessed image goes through the PyTorch
model and through cv2.dnn.readNet(ONNX file) on the CPU; the script prints the largest absolute
difference between the two output score tensors, the share of pixels whose argmax class agrees, and
the median time of one OpenCV DNN forward pass.

Usage (Debian 12: apt-get install python3-torch python3-opencv python3-numpy [python3-onnx]):

  convert_espnetv2_to_onnx.py --edgenets EDGENETS_DIR --s 2.0 \\
      --weights EDGENETS_DIR/model/segmentation/model_zoo/espnetv2/espnetv2_s_2.0_city_1024x512.pth \\
      --out espnetv2_s2.0.onnx [--height 768] [--width 1152] [--opset 11] \\
      [--image PHOTO.jpg] [--preview LABELS.png] [--runs 5] [--threads 2]

  --edgenets DIR    EdgeNets checkout (github sacmehta/EdgeNets) holding model/segmentation/espnetv2.py
  --s S             network width scale of the weights: 0.5, 1.0, 1.5 or 2.0 (the _s_S_ of the file name)
  --weights FILE    the .pth state dict (model/segmentation/model_zoo/espnetv2/espnetv2_s_S_city_1024x512.pth)
  --out FILE.onnx   where to write the ONNX model
  --height/--width  fixed input size of the exported network, multiples of 32 (default 768 x 1152: exactly
                    3:2, the aspect of the project's photos)
  --opset N         ONNX opset (default 11, which OpenCV 4.6's importer reads)
  --image FILE      test image for the verification; without it a synthetic image is made
  --preview FILE    also write the argmax label map (Cityscapes colours) of the test image there
  --runs N          timed OpenCV DNN forward passes after one warm-up (default 5; median printed)
  --threads N       OpenCV threads for the timing (default: OpenCV's own choice)

Preprocessing (from EdgeNets' test_segmentation.py, data_loader/segmentation/cityscapes.py and
transforms/): the image is read with PIL and converted to RGB, resized to the network size (PIL bilinear),
to_tensor (pixel / 255), then normalised with the ImageNet mean [0.485, 0.456, 0.406] and std
[0.229, 0.224, 0.225] (R, G, B). This script and sml resize with cv2.resize / its equivalent (bilinear
without PIL's antialiasing), then x = (pixel / 255 - mean) / std. Output: 1 x 20 x H x W logits (the
network ends in a bilinear upsampling to the input size); the 20 classes are EdgeNets'
CITYSCAPE_CLASS_LIST, the 19 Cityscapes train ids then 'background' (trained with Cityscapes' ignored
label 255 left out of the loss). Exit status 0 when the verification passes, 1 otherwise.
"""

import argparse
import copy
import hashlib
import math
import os
import statistics
import sys
import time
import types

import cv2
import numpy as np
import torch
import torch.nn.functional as F

# EdgeNets transforms/classification/data_transforms.py: MEAN, STD (ImageNet), RGB order, on pixel / 255.
MEAN_RGB = [0.485, 0.456, 0.406]
STD_RGB = [0.229, 0.224, 0.225]
NUM_CLASSES = 20  # len(CITYSCAPE_CLASS_LIST): 19 Cityscapes train ids + 'background'

# Cityscapes train-id colours (RGB); background drawn black.
PALETTE_RGB = [
    (128, 64, 128), (244, 35, 232), (70, 70, 70), (102, 102, 156), (190, 153, 153),
    (153, 153, 153), (250, 170, 30), (220, 220, 0), (107, 142, 35), (152, 251, 152),
    (70, 130, 180), (220, 20, 60), (255, 0, 0), (0, 0, 142), (0, 0, 70),
    (0, 60, 100), (0, 80, 100), (0, 0, 230), (119, 11, 32), (0, 0, 0)]

MAX_ABS_DIFF = 1e-2
MIN_ARGMAX_AGREEMENT = 0.999


def sha256(path):
    h = hashlib.sha256()
    with open(path, 'rb') as f:
        for block in iter(lambda: f.read(1 << 20), b''):
            h.update(block)
    return h.hexdigest()


def import_edgenets(edgenets_dir):
    if not os.path.isfile(os.path.join(edgenets_dir, 'model', 'segmentation', 'espnetv2.py')):
        sys.exit('no model/segmentation/espnetv2.py under %s: --edgenets must be an EdgeNets checkout'
                 % edgenets_dir)
    sys.path.insert(0, os.path.abspath(edgenets_dir))
    from model.segmentation import espnetv2 as seg  # noqa: E402
    from nn_layers import efficient_pyramid_pool as epp  # noqa: E402
    from nn_layers import cnn_utils  # noqa: E402
    try:
        from data_loader.segmentation.cityscapes import CITYSCAPE_CLASS_LIST
        if len(CITYSCAPE_CLASS_LIST) != NUM_CLASSES:
            sys.exit('CITYSCAPE_CLASS_LIST has %d classes, expected %d' % (len(CITYSCAPE_CLASS_LIST), NUM_CLASSES))
        print('classes (EdgeNets CITYSCAPE_CLASS_LIST): %s' % ', '.join(CITYSCAPE_CLASS_LIST))
    except ImportError as e:  # torchvision missing: the list is only printed
        print('class list not read (%s)' % e)
    return seg, epp, cnn_utils


def build_model(seg, s, weights):
    args = types.SimpleNamespace(s=s, classes=NUM_CLASSES, weights='', dataset='city', channels=3,
                                 num_classes=1000)
    model = seg.ESPNetv2Segmentation(args, classes=NUM_CLASSES, dataset='city')
    state = torch.load(weights, map_location='cpu')
    if isinstance(state, dict) and 'state_dict' in state:
        state = state['state_dict']
    state = {(k[len('module.'):] if k.startswith('module.') else k): v for k, v in state.items()}
    model.load_state_dict(state)  # strict: every tensor must match
    model.eval()
    return model


# ---- ONNX-friendly replacements (same arithmetic) -------------------------------------------------

def _pool_axis(x, n_out, axis):
    """Adaptive average pooling of x (NCHW) along axis 2 or 3 from its size to n_out cells, as
    torch's adaptive_avg_pool2d does (window i = [floor(i n / m), ceil((i + 1) n / m)))."""
    n_in = int(x.shape[axis])
    if n_in == n_out:
        return x
    if n_in % n_out == 0:
        r = n_in // n_out
        k = (r, 1) if axis == 2 else (1, r)
        return F.avg_pool2d(x, kernel_size=k, stride=k)
    c = int(x.shape[1])
    g = math.gcd(n_in, n_out)
    p, q = n_in // g, n_out // g  # p inputs -> q outputs, periodically
    # The weights are made in numpy so that the trace records them as constants.
    w = np.zeros((q, p), np.float32)
    for i in range(q):
        a = (i * p) // q
        b = -((-(i + 1) * p) // q)
        w[i, a:b] = 1.0 / (b - a)
    eye = np.eye(q, dtype=np.float32)
    shape = (q, 1, p, 1) if axis == 2 else (q, 1, 1, p)
    shape_t = (q, 1, q, 1) if axis == 2 else (q, 1, 1, q)
    wc = torch.from_numpy(np.tile(w.reshape(shape), (c, 1, 1, 1)))        # (c q, 1, p, 1)
    wt = torch.from_numpy(np.tile(eye.reshape(shape_t), (c, 1, 1, 1)))    # (c q, 1, q, 1)
    stride = (p, 1) if axis == 2 else (1, p)
    stride_t = (q, 1) if axis == 2 else (1, q)
    y = F.conv2d(x, wc, stride=stride, groups=c)              # (N, c q, g, W): window means
    return F.conv_transpose2d(y, wt, stride=stride_t, groups=c)  # (N, c, g q, W): laid out in order


def adaptive_avg_pool(x, size):
    return _pool_axis(_pool_axis(x, size[1], 3), size[0], 2)


def shuffle_channels(x, groups):
    """Channel shuffle (view as groups x n, transpose, flatten) as Slice + Concat."""
    c = int(x.shape[1])
    n = c // groups
    order = [g * n + j for j in range(n) for g in range(groups)]
    return torch.cat([x[:, k:k + 1] for k in order], 1)


def pyr_pool_forward(self, x):
    """EfficientPyrPool.forward of EdgeNets with the two replacements above."""
    hs = []
    x = self.projection_layer(x)
    height, width = int(x.shape[2]), int(x.shape[3])
    for i, stage in enumerate(self.stages):
        h_s = int(math.ceil(height * self.scales[i]))
        w_s = int(math.ceil(width * self.scales[i]))
        h_s = h_s if h_s > 5 else 5
        w_s = w_s if w_s > 5 else 5
        if self.scales[i] < 1.0:
            h = adaptive_avg_pool(x, (h_s, w_s))
            h = stage(h)
            h = F.interpolate(h, (height, width), mode='bilinear', align_corners=True)
        elif self.scales[i] > 1.0:
            h = F.interpolate(x, (h_s, w_s), mode='bilinear', align_corners=True)
            h = stage(h)
            h = adaptive_avg_pool(h, (height, width))
        else:
            h = stage(x)
        hs.append(h)
    out = torch.cat(hs, dim=1)
    merge = self.merge_layer
    out = merge[0](out)                            # BR
    out = shuffle_channels(out, merge[1].groups)   # Shuffle
    out = merge[2](out)                            # CBR
    out = merge[3](out)                            # Conv2d
    if self.last_layer_br:
        return self.br(out)
    return out


def exportable_copy(model, epp, cnn_utils):
    m = copy.deepcopy(model).eval()
    count = 0
    for mod in m.modules():
        if isinstance(mod, epp.EfficientPyrPool):
            assert isinstance(mod.merge_layer[1], cnn_utils.Shuffle)
            mod.forward = types.MethodType(pyr_pool_forward, mod)
            count += 1
    print('EfficientPyrPool modules rewritten for export: %d' % count)
    return m


# ---- images --------------------------------------------------------------------------------------

def read_test_image(path, width, height):
    if path:
        img = cv2.imread(path, cv2.IMREAD_COLOR)
        if img is None:
            sys.exit('cannot read %s' % path)
        return img, path
    rng = np.random.default_rng(0)
    img = np.zeros((height, width, 3), np.uint8)
    img[: height // 3] = (200, 150, 90)
    img[height // 3: 2 * height // 3] = (120, 125, 130)
    img[2 * height // 3: 3 * height // 4] = (40, 110, 60)
    img[3 * height // 4:] = (80, 80, 80)
    img = cv2.add(img, rng.integers(0, 20, img.shape, dtype=np.uint8))
    return img, 'synthetic %dx%d street-like image (seed 0)' % (width, height)


def preprocess(img_bgr, width, height):
    """As sml does it: bilinear resize (cv2), RGB, x = (pixel / 255 - mean) / std, NCHW float32."""
    x = cv2.resize(img_bgr, (width, height), interpolation=cv2.INTER_LINEAR).astype(np.float32)
    x = x[:, :, ::-1] / 255.0
    x = (x - np.array(MEAN_RGB, np.float32)) / np.array(STD_RGB, np.float32)
    return np.ascontiguousarray(x.transpose(2, 0, 1)[np.newaxis].astype(np.float32))


def preprocess_upstream(path, width, height):
    """EdgeNets' data_transform(): PIL RGB, PIL bilinear resize, to_tensor, normalize."""
    from PIL import Image
    img = Image.open(path).convert('RGB').resize((width, height), Image.BILINEAR)
    x = np.asarray(img, np.float32) / 255.0
    x = (x - np.array(MEAN_RGB, np.float32)) / np.array(STD_RGB, np.float32)
    return np.ascontiguousarray(x.transpose(2, 0, 1)[np.newaxis].astype(np.float32))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--edgenets', required=True, help='EdgeNets checkout')
    ap.add_argument('--s', type=float, required=True, help='width scale of the weights (0.5, 1.0, 1.5, 2.0)')
    ap.add_argument('--weights', required=True, help='ESPNetv2 Cityscapes weights (.pth)')
    ap.add_argument('--out', required=True, help='ONNX file to write')
    ap.add_argument('--height', type=int, default=768)
    ap.add_argument('--width', type=int, default=1152)
    ap.add_argument('--opset', type=int, default=11)
    ap.add_argument('--image', help='test image (default: a synthetic one)')
    ap.add_argument('--preview', help='write the label map of the test image (PNG)')
    ap.add_argument('--runs', type=int, default=5, help='timed OpenCV forward passes')
    ap.add_argument('--threads', type=int, default=0, help='OpenCV threads (0: OpenCV default)')
    args = ap.parse_args()
    if args.height % 32 or args.width % 32:
        sys.exit('--height and --width must be multiples of 32 (four stride-2 stages, decoder upsampling)')
    if args.threads > 0:
        cv2.setNumThreads(args.threads)
        torch.set_num_threads(args.threads)

    torch.set_grad_enabled(False)
    seg, epp, cnn_utils = import_edgenets(args.edgenets)
    model = build_model(seg, args.s, args.weights)
    print('parameters: %d' % sum(p.numel() for p in model.parameters()))
    export_model = exportable_copy(model, epp, cnn_utils)

    dummy = torch.zeros(1, 3, args.height, args.width)
    torch.onnx.export(export_model, dummy, args.out, opset_version=args.opset, do_constant_folding=True,
                      input_names=['input'], output_names=['scores'])
    print('wrote %s (%d bytes, opset %d, input 1x3x%dx%d)'
          % (args.out, os.path.getsize(args.out), args.opset, args.height, args.width))
    print('torch %s, OpenCV %s, numpy %s' % (torch.__version__, cv2.__version__, np.__version__))
    print('sha256 weights %s' % sha256(args.weights))
    print('sha256 onnx    %s' % sha256(args.out))
    try:
        import onnx
        g = onnx.load(args.out)
        onnx.checker.check_model(g)
        ops = {}
        for node in g.graph.node:
            ops[node.op_type] = ops.get(node.op_type, 0) + 1
        print('onnx.checker (onnx %s): ok; ops: %s' % (onnx.__version__, ', '.join(
            '%s %d' % kv for kv in sorted(ops.items(), key=lambda kv: -kv[1]))))
    except ImportError:
        print('python3-onnx not installed: onnx.checker skipped')

    img, image_desc = read_test_image(args.image, args.width, args.height)
    blob = preprocess(img, args.width, args.height)
    ref = model(torch.from_numpy(blob)).numpy()            # upstream network, unmodified
    rew = export_model(torch.from_numpy(blob)).numpy()     # the rewritten copy, in torch
    print('max |upstream - rewritten| in torch: %.3g' % float(np.abs(ref - rew).max()))

    cvnet = cv2.dnn.readNet(args.out)
    cvnet.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
    cvnet.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
    cvnet.setInput(blob)
    out = cvnet.forward()
    times = []
    for _ in range(args.runs):
        cvnet.setInput(blob)
        t0 = time.perf_counter()
        cvnet.forward()
        times.append(time.perf_counter() - t0)

    if out.shape != ref.shape:
        print('FAIL: OpenCV output shape %s, torch %s' % (out.shape, ref.shape))
        return 1
    max_diff = float(np.abs(out - ref).max())
    agree = float((out.argmax(1) == ref.argmax(1)).mean())
    labels = ref[0].argmax(0)
    hist = np.bincount(labels.ravel(), minlength=NUM_CLASSES) / labels.size
    print('test image: %s (%dx%d)' % (image_desc, img.shape[1], img.shape[0]))
    print('output: %s logits, range [%.2f, %.2f]' % ('x'.join(map(str, ref.shape)), ref.min(), ref.max()))
    print('max |torch - OpenCV DNN| of the scores: %.3g' % max_diff)
    print('argmax agreement: %.6f (%d of %d pixels differ)'
          % (agree, int((out.argmax(1) != ref.argmax(1)).sum()), labels.size))
    print('class shares (torch argmax): ' + ', '.join(
        '%d:%.3f' % (c, s) for c, s in enumerate(hist) if s >= 0.001))
    if args.image:
        try:
            up = model(torch.from_numpy(preprocess_upstream(args.image, args.width, args.height))).numpy()
            print('argmax agreement, cv2 resize vs upstream PIL resize (torch): %.4f'
                  % float((up.argmax(1) == ref.argmax(1)).mean()))
        except ImportError:
            pass
    print('OpenCV DNN forward, %d threads, %d runs: median %.3f s (min %.3f, max %.3f)'
          % (cv2.getNumThreads(), len(times), statistics.median(times), min(times), max(times)))
    if args.preview:
        colours = np.array([c[::-1] for c in PALETTE_RGB], np.uint8)
        shown = cv2.resize(img, (args.width, args.height))
        cv2.imwrite(args.preview, np.hstack([shown, colours[labels]]))
        print('wrote %s (resized image | label map)' % args.preview)
    ok = max_diff <= MAX_ABS_DIFF and agree >= MIN_ARGMAX_AGREEMENT
    print('verification: %s (max diff <= %g, agreement >= %g)'
          % ('PASS' if ok else 'FAIL', MAX_ABS_DIFF, MIN_ARGMAX_AGREEMENT))
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
