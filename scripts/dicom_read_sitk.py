#!/usr/bin/env python3
"""Reads one CT series (N slices of 512x512 int16, written here) with SimpleITK's ImageSeriesReader
and with `vena render DIR --slice axial` (the read and one slice), three times each, and prints the
medians side by side.

    python3 scripts/dicom_read_sitk.py N path/to/vena
"""
import os, sys, time, subprocess, statistics
import numpy as np, SimpleITK as sitk
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, generate_uid
out = os.path.join(os.environ.get('TMPDIR', '/tmp'), f'vena-bigct-{sys.argv[1] if len(sys.argv) > 1 else 200}')
n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
if not os.path.isdir(out) or len(os.listdir(out)) != n:
    os.makedirs(out, exist_ok=True)
    rng = np.random.default_rng(1)
    uid = generate_uid()
    for k in range(n):
        ds = Dataset()
        ds.SOPClassUID = '1.2.840.10008.5.1.4.1.1.2'; ds.SOPInstanceUID = generate_uid(); ds.Modality = 'CT'
        ds.SeriesInstanceUID = uid; ds.StudyInstanceUID = generate_uid(); ds.SeriesNumber = 1
        ds.Rows = ds.Columns = 512; ds.SamplesPerPixel = 1; ds.PhotometricInterpretation = 'MONOCHROME2'
        ds.BitsAllocated = 16; ds.BitsStored = 16; ds.HighBit = 15; ds.PixelRepresentation = 1
        ds.ImagePositionPatient = [-200, -200, k * 0.8]; ds.ImageOrientationPatient = [1, 0, 0, 0, 1, 0]
        ds.PixelSpacing = [0.78, 0.78]; ds.RescaleSlope = 1; ds.RescaleIntercept = -1024; ds.InstanceNumber = k + 1
        ds.PixelData = rng.integers(0, 2000, (512, 512), dtype=np.int16).tobytes()
        m = FileMetaDataset(); m.MediaStorageSOPClassUID = ds.SOPClassUID; m.MediaStorageSOPInstanceUID = ds.SOPInstanceUID
        m.TransferSyntaxUID = ExplicitVRLittleEndian; ds.file_meta = m
        ds.save_as(f'{out}/{k:04d}.dcm', enforce_file_format=True)
def itk():
    t = time.perf_counter(); r = sitk.ImageSeriesReader(); r.SetFileNames(r.GetGDCMSeriesFileNames(out)); im = r.Execute(); return time.perf_counter() - t
def vena():
    t = time.perf_counter(); subprocess.run([sys.argv[2], 'render', out, '--slice', 'axial', '-o', out + '.png'], check=True, capture_output=True); return time.perf_counter() - t
a = [itk() for _ in range(3)]; b = [vena() for _ in range(3)]
print(f'{n} slices of 512x512 int16: SimpleITK ImageSeriesReader median {statistics.median(a):.3f} s {a}; vena render --slice (read + one slice) median {statistics.median(b):.3f} s {b}; ratio {statistics.median(b)/statistics.median(a):.2f}')
