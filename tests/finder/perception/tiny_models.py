"""Tiny randomly initialised transformers models and processors built from files written here.

They exercise the adapters' plumbing (shapes, pre/post-processing, label mapping): their outputs
mean nothing. Import only after ``pytest.importorskip("transformers")``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch
import transformers as tf

LETTERS = "abcdefghijklmnopqrstuvwxyz"


def clip_tokenizer(tmp: Path) -> Any:
    vocab = {"<|startoftext|>": 0, "<|endoftext|>": 1}
    for i, ch in enumerate(LETTERS):
        vocab[ch] = 2 + i
        vocab[ch + "</w>"] = 28 + i
    (tmp / "vocab.json").write_text(json.dumps(vocab))
    (tmp / "merges.txt").write_text("#version: 0.2\n")
    return tf.CLIPTokenizer(str(tmp / "vocab.json"), str(tmp / "merges.txt"))


def bert_tokenizer(tmp: Path) -> Any:
    words = ["[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", "a", "photo", "of", "tv", "bed", "toaster", "sofa"]
    (tmp / "bert_vocab.txt").write_text("\n".join(words))
    return tf.BertTokenizer(str(tmp / "bert_vocab.txt"))


def _vision(image_size: int) -> dict[str, Any]:
    return dict(hidden_size=32, intermediate_size=37, num_hidden_layers=1, num_attention_heads=2,
                image_size=image_size, patch_size=8)


def owlvit(tmp: Path) -> tuple[Any, Any]:
    torch.manual_seed(0)
    text = dict(hidden_size=32, intermediate_size=37, num_hidden_layers=1, num_attention_heads=2, vocab_size=64,
                max_position_embeddings=64, bos_token_id=0, eos_token_id=1, pad_token_id=1)
    model = tf.OwlViTForObjectDetection(tf.OwlViTConfig(text_config=text, vision_config=_vision(32), projection_dim=32))
    size = {"height": 32, "width": 32}
    processor = tf.OwlViTProcessor(
        image_processor=tf.OwlViTImageProcessor(size=size, crop_size=size), tokenizer=clip_tokenizer(tmp)
    )
    return model, processor


def blip2_itm(tmp: Path) -> tuple[Any, Any]:
    torch.manual_seed(0)
    qformer = dict(hidden_size=32, num_hidden_layers=1, num_attention_heads=2, intermediate_size=37,
                   encoder_hidden_size=32, vocab_size=16, max_position_embeddings=32,
                   use_qformer_text_input=True)
    config = tf.Blip2Config(vision_config=_vision(32), qformer_config=qformer, num_query_tokens=4,
                            image_text_hidden_size=16)
    model = tf.Blip2ForImageTextRetrieval(config)
    processor = tf.Blip2Processor(
        image_processor=tf.BlipImageProcessor(size={"height": 32, "width": 32}), tokenizer=bert_tokenizer(tmp)
    )
    return model, processor


def sam() -> tuple[Any, Any]:
    torch.manual_seed(0)
    vision = dict(hidden_size=32, intermediate_size=37, num_hidden_layers=1, num_attention_heads=2, image_size=64,
                  patch_size=16, output_channels=16, num_pos_feats=8, global_attn_indexes=[0], window_size=2,
                  mlp_dim=37)
    config = tf.SamConfig(
        vision_config=vision,
        prompt_encoder_config=dict(hidden_size=16, image_size=64, patch_size=16, mask_input_channels=4),
        mask_decoder_config=dict(
            hidden_size=16, mlp_dim=32, num_hidden_layers=1, num_attention_heads=2, iou_head_hidden_dim=16
        ),
    )
    image_processor = tf.SamImageProcessor(size={"longest_edge": 64}, pad_size={"height": 64, "width": 64})
    return tf.SamModel(config), tf.SamProcessor(image_processor=image_processor)
