# Shear-test data of the thesis (Appendix 7 and 8, Tables A2-A10), numbers as printed.
# Material: limestone Calcit MX10; vibrating Jenike shear cell (thesis Table 4), the whole cell
# vibrated horizontally, perpendicular to shearing, sinusoidal at 50 Hz, during pre-shear and
# shear (method B of thesis Table 2).  Analyse with:  granflow shear --example thesis
dataset: thesis
description: >-
  Limestone Calcit MX10 on a vibrating Jenike shear cell (thesis chapter 3, Tables A2-A10):
  yield loci 1 and 2 at v_peak = 0, 10, 20 mm/s; wall shear on stainless steel X5CrNi 18.10.
frequency_hz: 50
yield_loci:
  - {source: A2, file: tableA2_yield_locus_0mms_YL1.csv, yield_locus: 1, v_peak_mm_s: 0}
  - {source: A3, file: tableA3_yield_locus_0mms_YL2.csv, yield_locus: 2, v_peak_mm_s: 0}
  - {source: A4, file: tableA4_yield_locus_10mms_YL1.csv, yield_locus: 1, v_peak_mm_s: 10}
  - {source: A5, file: tableA5_yield_locus_10mms_YL2.csv, yield_locus: 2, v_peak_mm_s: 10}
  - {source: A6, file: tableA6_yield_locus_20mms_YL1.csv, yield_locus: 1, v_peak_mm_s: 20}
  - {source: A7, file: tableA7_yield_locus_20mms_YL2.csv, yield_locus: 2, v_peak_mm_s: 20}
# Wall tables: v_peak per reading from the ring acceleration a_m_s2 at frequency_hz.
wall:
  - {source: A8, file: tableA8_wall_shear.csv}
  - {source: A9, file: tableA9_wall_shear.csv}
  - {source: A10, file: tableA10_wall_shear.csv}
notes:
  - "tableA2_A7_average_deviation.csv holds the printed 'average'/'deviation' rows of A2-A7 (not analysed)."
  - "Table A4's sigma/tau columns equal Table A2's digit for digit (densities and accelerations differ): probably a transcription error in the thesis."
  - "In Tables A8-A10 the columns labelled tau_min and tau_max are swapped wherever they differ; their mean is used."
  - "Thesis Eq. 3.18 as printed divides beta_w by tau_w; the corrected form divides by tau_w0."
