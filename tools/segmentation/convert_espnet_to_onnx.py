#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Convert ESPNet's Cityscapes weights (PyTorch) to ONNX for OpenCV's DNN module, and verify the result.

ESPNet (Mehta et al., ECCV 2018, MIT licence) is not part of sml. This script imports the network
definition, test/Model.py, from an ESPNet checkout that the user points to, builds ESPNet(classes=20,
p=2, q=8) as ESPNet's test/VisualizeResults.py does for the decoder weights, loads the weights, and
exports the network with torch.onnx.export (constant folding on) at one fixed input size.

Then it checks the ONNX file the way sml will use it: one preprocessed image goes through the PyTorch
model and through cv2.dnn.readNet(ONNX file) on the CPU; the script prints the largest absolute
difference between the two output score tensors, the share of pixels whose argmax class agrees, and
the median time of one OpenCV DNN forward pass.

Usage (Debian 12: apt-get install python3-torch python3-opencv python3-numpy [python3-onnx]):

  convert_espnet_to_onnx.py --espnet ESPNET_DIR --weights ESPNET_DIR/pretrained/decoder/espnet_p_2_q_8.pth \\
      --out espnet_p2_q8.onnx [--height 768] [--width 1152] [--opset 11] \\
      [--image PHOTO.jpg] [--preview LABELS.png] [--runs 5]

  --espnet DIR      ESPNet checkout (github sacmehta/ESPNet) holding test/Model.py
  --weights FILE    the .pth state dict (pretrained/decoder/espnet_p_2_q_8.pth for Cityscapes)
  --out FILE.onnx   where to write the ONNX model
  --height/--width  fixed input size of the exported network, multiples of 8 (default 768 x 1152:
                    exactly 3:2, the aspect of the project's photos; a 4:3 photo resized to it is
                    stretched by 12.5 %, the same stretch that ESPNet's 1280x720 training scale
                    applied to 2:1 Cityscapes frames)
  --opset N         ONNX opset (default 11, which OpenCV 4.6's importer reads)
  --image FILE      test image for the verification (a street or building photo is best); without
                    it a synthetic image is made
  --preview FILE    also write the argmax label map (Cityscapes colours) of the test image there
  --runs N          timed OpenCV DNN forward passes after one warm-up (default 5; median printed)

Preprocessing (from ESPNet's test/VisualizeResults.py and train/): the image is read with cv2.imread,
so channels are in BGR order; per channel x = (pixel - mean) / std / 255 with pixel in 0..255,
mean = [72.3923111, 82.90893555, 73.15840149] and std = [45.3192215, 46.15289307, 44.91483307]
(B, G, R); the upstream code normalises first and then resizes bilinearly, which for a linear
interpolation is the same as resizing first. Output: 1 x 20 x H x W logits (ESPNet's decoder ends in
a transposed convolution back to the input size); channel 19 is the Cityscapes "void" pixels (upstream
maps it to label id 0, unlabeled). Exit status 0 when the verification passes, 1 otherwise.
"""

import argparse
import hashlib
import importlib.util
import os
import statistics
import sys
import time

import cv2
import numpy as np
import torch

# ESPNet test/VisualizeResults.py, evaluateModel(): global mean and std, in cv2.imread's BGR order.
MEAN_BGR = [72.3923111, 82.90893555, 73.15840149]
STD_BGR = [45.3192215, 46.15289307, 44.91483307]
NUM_CLASSES = 20  # 19 Cityscapes train ids + 1 void channel (ESPNet's --classes default)

# Cityscapes train-id colours (RGB), as in ESPNet's palette; void drawn black.
PALETTE_RGB = [
    (128, 64, 128), (244, 35, 232), (70, 70, 70), (102, 102, 156), (190, 153, 153),
    (153, 153, 153), (250, 170, 30), (220, 220, 0), (107, 142, 35), (152, 251, 152),
    (70, 130, 180), (220, 20, 60), (255, 0, 0), (0, 0, 142), (0, 0, 70),
    (0, 60, 100), (0, 80, 100), (0, 0, 230), (119, 11, 32), (0, 0, 0)]

# Thresholds of the verification: float32 runtimes differ by rounding only.
MAX_ABS_DIFF = 1e-2
MIN_ARGMAX_AGREEMENT = 0.999


def sha256(path):
    h = hashlib.sha256()
    with open(path, 'rb') as f:
        for block in iter(lambda: f.read(1 << 20), b''):
            h.update(block)
    return h.hexdigest()


def load_espnet_module(espnet_dir):
    """Import test/Model.py of the ESPNet checkout as a module, without copying it."""
    model_py = os.path.join(espnet_dir, 'test', 'Model.py')
    if not os.path.isfile(model_py):
        sys.exit('no test/Model.py under %s: --espnet must be an ESPNet checkout' % espnet_dir)
    spec = importlib.util.spec_from_file_location('espnet_model', model_py)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    visualize = os.path.join(espnet_dir, 'test', 'VisualizeResults.py')
    if os.path.isfile(visualize):
        text = open(visualize).read()
        if not all(repr(v) in text for v in MEAN_BGR + STD_BGR):
            print('warning: the mean/std in %s differ from the ones this script uses' % visualize)
    return module


class Exportable(torch.nn.Module):
    """ESPNet assigns a plain list to self.modules, hiding nn.Module.modules(), which
    torch.onnx.export calls; a wrapper around it has the method again."""

    def __init__(self, espnet):
        super().__init__()
        self.espnet = espnet

    def forward(self, x):
        return self.espnet(x)


def build_model(espnet_dir, weights):
    net = load_espnet_module(espnet_dir)
    model = net.ESPNet(NUM_CLASSES, 2, 8)  # as VisualizeResults.py --modelType 1 --p 2 --q 8
    state = torch.load(weights, map_location='cpu')
    if isinstance(state, dict) and 'state_dict' in state:
        state = state['state_dict']
    # Weights saved from nn.DataParallel carry a 'module.' prefix.
    state = {(k[len('module.'):] if k.startswith('module.') else k): v for k, v in state.items()}
    model.load_state_dict(state)  # strict: every tensor must match
    model.eval()
    return Exportable(model).eval()


def read_test_image(path, width, height):
    if path:
        img = cv2.imread(path, cv2.IMREAD_COLOR)  # BGR, as ESPNet reads its images
        if img is None:
            sys.exit('cannot read %s' % path)
        return img, path
    # Synthetic scene: sky-blue top, grey facade with windows, dark road, green band, noise.
    rng = np.random.default_rng(0)
    img = np.zeros((height, width, 3), np.uint8)
    img[: height // 3] = (200, 150, 90)
    img[height // 3: 2 * height // 3] = (120, 125, 130)
    for x in range(width // 16, width, width // 8):
        for y in range(height // 3 + height // 24, 2 * height // 3 - height // 12, height // 8):
            img[y: y + height // 16, x: x + width // 16] = (60, 50, 40)
    img[2 * height // 3: 3 * height // 4] = (40, 110, 60)
    img[3 * height // 4:] = (80, 80, 80)
    img = cv2.add(img, rng.integers(0, 20, img.shape, dtype=np.uint8))
    return img, 'synthetic %dx%d street-like image (seed 0)' % (width, height)


def preprocess(img_bgr, width, height):
    """ESPNet's evaluateModel() order: normalise in BGR, resize bilinearly, divide by 255, NCHW."""
    x = img_bgr.astype(np.float32)
    for c in range(3):
        x[:, :, c] -= MEAN_BGR[c]
    for c in range(3):
        x[:, :, c] /= STD_BGR[c]
    x = cv2.resize(x, (width, height))
    x /= 255
    return np.ascontiguousarray(x.transpose(2, 0, 1)[np.newaxis])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--espnet', required=True, help='ESPNet checkout holding test/Model.py')
    ap.add_argument('--weights', required=True, help='ESPNet decoder weights (.pth)')
    ap.add_argument('--out', required=True, help='ONNX file to write')
    ap.add_argument('--height', type=int, default=768)
    ap.add_argument('--width', type=int, default=1152)
    ap.add_argument('--opset', type=int, default=11)
    ap.add_argument('--image', help='test image (default: a synthetic one)')
    ap.add_argument('--preview', help='write the label map of the test image (PNG)')
    ap.add_argument('--runs', type=int, default=5, help='timed OpenCV forward passes')
    args = ap.parse_args()
    if args.height % 8 or args.width % 8:
        sys.exit('--height and --width must be multiples of 8 (three stride-2 stages)')

    torch.set_grad_enabled(False)
    model = build_model(args.espnet, args.weights)
    dummy = torch.zeros(1, 3, args.height, args.width)
    torch.onnx.export(model, dummy, args.out, opset_version=args.opset, do_constant_folding=True,
                      input_names=['input'], output_names=['scores'])
    print('wrote %s (%d bytes, opset %d, input 1x3x%dx%d)'
          % (args.out, os.path.getsize(args.out), args.opset, args.height, args.width))
    print('torch %s, OpenCV %s, numpy %s' % (torch.__version__, cv2.__version__, np.__version__))
    print('sha256 weights %s' % sha256(args.weights))
    print('sha256 onnx    %s' % sha256(args.out))
    try:
        import onnx
        onnx.checker.check_model(onnx.load(args.out))
        print('onnx.checker (onnx %s): ok' % onnx.__version__)
    except ImportError:
        print('python3-onnx not installed: onnx.checker skipped')

    img, image_desc = read_test_image(args.image, args.width, args.height)
    blob = preprocess(img, args.width, args.height)
    ref = model(torch.from_numpy(blob)).numpy()

    cvnet = cv2.dnn.readNet(args.out)
    cvnet.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
    cvnet.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
    cvnet.setInput(blob)
    out = cvnet.forward()  # warm-up pass, also the one compared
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
    print('OpenCV DNN forward, %d threads, %d runs: median %.3f s (min %.3f, max %.3f)'
          % (cv2.getNumThreads(), len(times), statistics.median(times), min(times), max(times)))
    if args.preview:
        colours = np.array([c[::-1] for c in PALETTE_RGB], np.uint8)  # to BGR for imwrite
        shown = cv2.resize(img, (args.width, args.height))
        cv2.imwrite(args.preview, np.hstack([shown, colours[labels]]))
        print('wrote %s (resized image | label map)' % args.preview)
    ok = max_diff <= MAX_ABS_DIFF and agree >= MIN_ARGMAX_AGREEMENT
    print('verification: %s (max diff <= %g, agreement >= %g)'
          % ('PASS' if ok else 'FAIL', MAX_ABS_DIFF, MIN_ARGMAX_AGREEMENT))
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
