"""Nets (near/far ConvNets) and torch datasets over prepared sets."""
