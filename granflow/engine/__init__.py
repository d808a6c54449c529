"""The numba cycles. Importing the package fixes numba's threading layer (omp, else workqueue;
never tbb unless asked: engine/threads.py) before any kernel can launch threads."""
from granflow.engine.threads import choose_layer

choose_layer()
