"""Engineered features from the FSR stream (FFT weight estimate, Haar-DWT slip energy).

Pure numpy/pywavelets, no MuJoCo, so it runs on recorded traces too.  Built under issue 3;
empty until then.
"""
