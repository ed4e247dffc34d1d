"""Image-text scene scorers over user-supplied local weights: BLIP-2 ITM (the paper's) and CLIP.

Both return the cosine similarity between the image and each target prompt: BLIP-2's contrastive
image-text score (``Blip2ForImageTextRetrieval`` with ``use_image_text_matching_head=False``, the
best of its query tokens) and CLIP's normalised embedding dot product. Models are passed in built
(tests use tiny random ones) or loaded by ``from_local``; nothing is downloaded.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from finder.perception.detector import DetectorError, check_rgb
from finder.perception.local_models import require_module, require_path
from finder.perception.text_embedders import apply_prompt
from finder.types import Detection, RgbdFrame


class Blip2ItmScorer:
    """S(I, o_t) = BLIP-2 ITC cosine of the frame's RGB and "a photo of a {target}"."""

    def __init__(self, model: Any, processor: Any, prompt: str = "a photo of a {x}") -> None:
        self.model = model.eval()
        self.processor = processor
        self.prompt = prompt

    @classmethod
    def from_local(cls, path: Path | str, prompt: str = "a photo of a {x}") -> Blip2ItmScorer:
        p = require_path(path, "BLIP-2 ITM")
        tf = require_module("transformers", "transformers")
        model = tf.Blip2ForImageTextRetrieval.from_pretrained(str(p), local_files_only=True)
        return cls(model, tf.Blip2Processor.from_pretrained(str(p), local_files_only=True), prompt)

    def score(self, frame: RgbdFrame, detections: Sequence[Detection], targets: Sequence[str]) -> NDArray[np.float32]:
        if not targets:
            return np.zeros(0, dtype=np.float32)
        torch = require_module("torch", "torch")
        inputs = self.processor(
            images=check_rgb(frame), text=apply_prompt(self.prompt, targets), return_tensors="pt", padding=True
        )
        with torch.no_grad():
            out = self.model(**inputs, use_image_text_matching_head=False)
        sims = out.logits_per_image.reshape(-1).numpy().astype(np.float32)
        if sims.shape != (len(targets),):
            raise DetectorError(f"BLIP-2 returned {sims.shape} scores for {len(targets)} targets")
        return np.clip(sims, -1.0, 1.0)


class ClipScorer:
    """S(I, o_t) = cosine of CLIP image and text embeddings (an open_clip or compatible model).

    ``preprocess`` maps an (H, W, 3) uint8 RGB array to a (3, S, S) float tensor; ``tokenize``
    maps prompts to token ids; ``model`` has ``encode_image`` and ``encode_text``.
    """

    def __init__(self, model: Any, preprocess: Callable[[NDArray[np.uint8]], Any],
                 tokenize: Callable[[list[str]], Any], prompt: str = "a photo of a {x}") -> None:
        self.model = model.eval()
        self.preprocess = preprocess
        self.tokenize = tokenize
        self.prompt = prompt

    @classmethod
    def from_local(cls, architecture: str, checkpoint: Path | str, prompt: str = "a photo of a {x}") -> ClipScorer:
        """An open_clip model, e.g. ``("ViT-B-32", "/models/open_clip_vit_b32.bin")``."""
        p = require_path(checkpoint, "CLIP (open_clip)")
        open_clip = require_module("open_clip", "open_clip_torch")
        pil = require_module("PIL.Image", "pillow")
        model, _, pil_preprocess = open_clip.create_model_and_transforms(architecture, pretrained=str(p))
        tokenizer = open_clip.get_tokenizer(architecture)
        return cls(model, lambda rgb: pil_preprocess(pil.fromarray(rgb)), tokenizer, prompt)

    def score(self, frame: RgbdFrame, detections: Sequence[Detection], targets: Sequence[str]) -> NDArray[np.float32]:
        if not targets:
            return np.zeros(0, dtype=np.float32)
        torch = require_module("torch", "torch")
        image = self.preprocess(check_rgb(frame)).unsqueeze(0)
        with torch.no_grad():
            img = self.model.encode_image(image)
            txt = self.model.encode_text(self.tokenize(apply_prompt(self.prompt, targets)))
        img = torch.nn.functional.normalize(img.float(), dim=-1)
        txt = torch.nn.functional.normalize(txt.float(), dim=-1)
        return (txt @ img[0]).numpy().astype(np.float32)
