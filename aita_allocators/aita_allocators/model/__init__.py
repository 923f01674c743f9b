"""Cornejo's abstract model: a colony without an arena, exact or noisy feedback."""
