#!/usr/bin/env python3
"""Writes the DICOM test series in tests/data/dicom from known volumes, and what SimpleITK's
ImageSeriesReader reads from each (tests/data/dicom/expected.json): the reference the DICOM
reader's tests compare with.

Needs PyPI's pydicom, SimpleITK, numpy and imagecodecs (JPEG baseline, lossless and 2000). Every
file is made here from arrays; no third-party data.

    python3 scripts/make_dicom_fixtures.py [OUT_DIR]
"""
import json
import os
import random
import shutil
import sys

import imagecodecs
import numpy as np
import SimpleITK as sitk
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.encaps import encapsulate
from pydicom.uid import (
    JPEG2000Lossless,
    JPEGBaseline8Bit,
    JPEGLosslessSV1,
    DeflatedExplicitVRLittleEndian,
    ExplicitVRLittleEndian,
    ImplicitVRLittleEndian,
    RLELossless,
    generate_uid,
)

OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "data", "dicom")
rng = random.Random(20261225)
STUDY = generate_uid(entropy_srcs=["vena study"])


def rotation(z_deg, x_deg):
    z, x = np.radians(z_deg), np.radians(x_deg)
    rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    return rz @ rx


def base(modality, series_uid, number, description, rows, cols):
    ds = Dataset()
    ds.SOPClassUID = "1.2.840.10008.5.1.4.1.1.2" if modality == "CT" else "1.2.840.10008.5.1.4.1.1.4"
    ds.Modality = modality
    ds.PatientName = "Phantom^Vena"
    ds.PatientID = "VENA-0001"
    ds.StudyInstanceUID = STUDY
    ds.SeriesInstanceUID = series_uid
    ds.SeriesNumber = number
    ds.SeriesDescription = description
    ds.FrameOfReferenceUID = generate_uid(entropy_srcs=["vena frame"])
    ds.Rows, ds.Columns = rows, cols
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    return ds


def save(ds, path, syntax):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = ds.SOPClassUID
    meta.MediaStorageSOPInstanceUID = ds.SOPInstanceUID
    meta.TransferSyntaxUID = syntax
    ds.file_meta = meta
    os.makedirs(os.path.dirname(path), exist_ok=True)
    ds.save_as(path, enforce_file_format=True)


def series(folder, volume, *, modality="CT", number=1, description="", spacing=(0.8, 0.7, 1.25),
           origin=(-40.0, 25.0, 110.0), turn=(20.0, 15.0), slope=1.0, intercept=0.0, syntax=ExplicitVRLittleEndian,
           positions=None, bits=None, names="random"):
    """One series of `volume` (slices, rows, columns) of stored values, one file a slice."""
    k_n, rows, cols = volume.shape
    uid = generate_uid(entropy_srcs=[folder, str(number), description])
    r = rotation(*turn)
    row_dir, col_dir, normal = r[:, 0], r[:, 1], r[:, 2]
    order = list(range(k_n))
    rng.shuffle(order)
    for n, k in enumerate(order):
        ds = base(modality, uid, number, description, rows, cols)
        ds.SOPInstanceUID = generate_uid(entropy_srcs=[folder, uid, str(k)])
        # Instance numbers that do not follow the slices: sorting by them would be wrong.
        ds.InstanceNumber = (k * 7) % k_n + 1
        at = positions[k] if positions is not None else k * spacing[2]
        p = np.array(origin) + normal * at
        ds.ImagePositionPatient = [f"{v:.6f}" for v in p]
        ds.ImageOrientationPatient = [f"{v:.6f}" for v in (*row_dir, *col_dir)]
        ds.PixelSpacing = [f"{spacing[1]:.4f}", f"{spacing[0]:.4f}"]
        ds.SliceThickness = "9.9"  # deliberately wrong: the spacing comes from the positions
        ds.RescaleSlope, ds.RescaleIntercept = f"{slope}", f"{intercept}"
        plane = volume[k]
        signed = plane.dtype.kind == "i"
        ds.BitsAllocated = plane.dtype.itemsize * 8
        ds.BitsStored = bits or ds.BitsAllocated
        ds.HighBit = ds.BitsStored - 1
        ds.PixelRepresentation = 1 if signed else 0
        if syntax == JPEGBaseline8Bit:
            ds.PixelData = encapsulate([imagecodecs.jpeg8_encode(plane, level=95)])
            ds.LossyImageCompression = "01"
        elif syntax == JPEGLosslessSV1:
            ds.PixelData = encapsulate([imagecodecs.ljpeg_encode(plane, bitspersample=ds.BitsStored)])
        elif syntax == JPEG2000Lossless:
            # One resolution level: openjpeg refuses the default five on an image this small.
            ds.PixelData = encapsulate([imagecodecs.jpeg2k_encode(
                plane, level=0, codecformat="J2K", reversible=True, bitspersample=ds.BitsStored, resolutions=1)])
        else:
            ds.PixelData = plane.tobytes()
        if syntax in (JPEGBaseline8Bit, JPEGLosslessSV1, JPEG2000Lossless):
            ds["PixelData"].VR = "OB"
            ds["PixelData"].is_undefined_length = True
        name = f"{rng.getrandbits(40):010x}" if names == "random" else f"slice{n:03d}.dcm"
        path = os.path.join(OUT, folder, name)
        if syntax == RLELossless:
            ds.file_meta = FileMetaDataset()
            ds.file_meta.TransferSyntaxUID = ExplicitVRLittleEndian
            ds.compress(syntax, plane, encoding_plugin="pydicom")
            save(ds, path, syntax)
        else:
            save(ds, path, syntax)
    return uid


def enhanced(folder, volume, spacing=(0.6, 0.5, 2.0), origin=(10.0, -20.0, 30.0), turn=(-10.0, 25.0)):
    """One enhanced MR file of the slices as frames, each frame placed by its functional groups."""
    k_n, rows, cols = volume.shape
    uid = generate_uid(entropy_srcs=[folder])
    r = rotation(*turn)
    ds = base("MR", uid, 7, "enhanced multi-frame", rows, cols)
    ds.SOPClassUID = "1.2.840.10008.5.1.4.1.1.4.1"
    ds.SOPInstanceUID = generate_uid(entropy_srcs=[folder, "instance"])
    ds.NumberOfFrames = k_n
    ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 0
    shared = Dataset()
    o = Dataset()
    o.ImageOrientationPatient = [f"{v:.6f}" for v in (*r[:, 0], *r[:, 1])]
    shared.PlaneOrientationSequence = [o]
    m = Dataset()
    m.PixelSpacing = [f"{spacing[1]}", f"{spacing[0]}"]
    m.SliceThickness = "1.0"
    shared.PixelMeasuresSequence = [m]
    t = Dataset()
    t.RescaleSlope, t.RescaleIntercept, t.RescaleType = "0.5", "-3", "US"
    shared.PixelValueTransformationSequence = [t]
    ds.SharedFunctionalGroupsSequence = [shared]
    frames = []
    order = list(range(k_n))
    rng.shuffle(order)  # frames stored out of order: each frame's position places it
    for k in order:
        f = Dataset()
        p = Dataset()
        p.ImagePositionPatient = [f"{v:.6f}" for v in np.array(origin) + r[:, 2] * k * spacing[2]]
        f.PlanePositionSequence = [p]
        frames.append(f)
    ds.PerFrameFunctionalGroupsSequence = frames
    ds.PixelData = np.stack([volume[k] for k in order]).tobytes()
    save(ds, os.path.join(OUT, folder, "enhanced.dcm"), ExplicitVRLittleEndian)
    return uid, order


def itk(folder, uid):
    reader = sitk.ImageSeriesReader()
    files = reader.GetGDCMSeriesFileNames(os.path.join(OUT, folder), uid)
    reader.SetFileNames(files)
    image = reader.Execute()
    return {
        "files": len(files),
        "size": list(image.GetSize()),
        "origin": list(image.GetOrigin()),
        "spacing": list(image.GetSpacing()),
        "direction": list(image.GetDirection()),
        "values": sitk.GetArrayFromImage(image).astype(float).ravel().tolist(),
    }


def cta(path):
    dims = (40, 40, 50)  # x, y, z
    origin = np.array([-20.0, -20.0, 0.0])
    zz, yy, xx = np.meshgrid(*(np.arange(n, dtype=float) for n in dims[::-1]), indexing="ij")
    p = np.stack([xx + origin[0], yy + origin[1], zz + origin[2]], axis=-1)

    def dist(a, b):
        a, b = np.array(a), np.array(b)
        t = np.clip(((p - a) @ (b - a)) / ((b - a) @ (b - a)), 0, 1)
        return np.linalg.norm(p - (a + t[..., None] * (b - a)), axis=-1)

    d = np.minimum(np.minimum(dist([0, 0, 2], [0, 0, 25]), dist([0, 0, 25], [-11, 0, 48])), dist([0, 0, 25], [11, 0, 48]))
    vessel = d <= 3.0
    bone = (p[..., 0] > 9) & (p[..., 0] < 16) & (p[..., 1] > 2) & (p[..., 2] > 36) & (p[..., 2] < 44) & ~vessel
    wall = np.clip(3.5 - d, 0, 1)
    values = np.where(bone, 1000.0, 40.0 + 260.0 * wall) + np.random.default_rng(7).normal(0, 15, d.shape)
    image = sitk.GetImageFromArray(np.round(values).astype(np.int16))
    image.SetOrigin(tuple(origin))
    image.SetSpacing((1.0, 1.0, 1.0))
    os.makedirs(os.path.dirname(path), exist_ok=True)
    sitk.WriteImage(image, path)
    return {"truth_voxels": int(vessel.sum()), "bone_voxels": int(bone.sum()), "seed": [0.0, 0.0, 10.0],
            "left_end": [-10.0, 0.0, 46.0], "right_end": [10.0, 0.0, 46.0]}


def main():
    if os.path.isdir(OUT):
        shutil.rmtree(OUT)
    expected = {}
    ijk = np.indices((8, 10, 12))
    ct = (ijk[2] * 3 + ijk[1] * 40 + ijk[0] * 400 - 500).astype(np.int16)  # stored; HU = stored − 1024
    mr = (ijk[2, :5, :6, :8] * 11 + ijk[1, :5, :6, :8] * 90 + ijk[0, :5, :6, :8] * 700).astype(np.uint16)
    # A study: a tilted CT series with shuffled file names and instance numbers, an MR series in a
    # folder below it, and a file that is not DICOM.
    a = series("study", ct, number=3, description="CTA tilted", intercept=-1024.0)
    b = series("study/mr", mr, modality="MR", number=5, description="MR axial", turn=(0.0, 0.0), slope=2.0,
               intercept=10.0, syntax=ImplicitVRLittleEndian, origin=(5.0, 6.0, 7.0), spacing=(1.0, 1.1, 3.0))
    with open(os.path.join(OUT, "study", "notes.txt"), "w") as f:
        f.write("not a DICOM file\n")
    expected["study"] = {"3": itk("study", a), "5": itk("study/mr", b)}
    # A missing slice: positions 0, 1, 2, 4, 5 (× 1.25 mm).
    g = series("gap", ct[:5], number=9, description="missing slice", positions=[0.0, 1.25, 2.5, 5.0, 6.25],
               names="ordered")
    expected["gap"] = {"9": {"uid": g, "stored": ct[:5].astype(float).ravel().tolist()}}
    # The transfer syntaxes, on a 12-bit unsigned CT (and an 8-bit one for JPEG baseline).
    ct12 = (ijk[2, :4, :6, :8] * 50 + ijk[1, :4, :6, :8] * 200 + ijk[0, :4, :6, :8] * 800 + 17).astype(np.uint16)
    ct8 = (ijk[2, :4, :6, :8] * 9 + ijk[1, :4, :6, :8] * 20 + ijk[0, :4, :6, :8] * 30 + 40).astype(np.uint8)
    for name, syntax in [("implicit", ImplicitVRLittleEndian), ("deflate", DeflatedExplicitVRLittleEndian),
                         ("rle", RLELossless), ("jpeg-lossless", JPEGLosslessSV1),
                         ("jpeg2000-lossless", JPEG2000Lossless), ("jpeg-baseline", JPEGBaseline8Bit)]:
        volume = ct8 if syntax == JPEGBaseline8Bit else ct12
        uid = series(f"syntax/{name}", volume, number=11, description=name, intercept=-1024.0, syntax=syntax,
                     bits=8 if syntax == JPEGBaseline8Bit else 12)
        expected[f"syntax/{name}"] = {"11": itk(f"syntax/{name}", uid)}
    # Enhanced multi-frame.
    e, order = enhanced("enhanced", mr)
    expected["enhanced"] = {"7": {"uid": e, "stored": mr.astype(float).ravel().tolist(), "slope": 0.5, "intercept": -3.0,
                                  "spacing": [0.6, 0.5, 2.0], "origin": [10.0, -20.0, 30.0],
                                  "direction": rotation(-10.0, 25.0).ravel().tolist()}}
    # A synthetic CTA for `vena segment`: a Y of contrast (300 HU, radius 3 mm) over soft tissue
    # (40 HU), noise of σ 15 HU, a bone block (1000 HU) touching the right branch; 1 mm voxels,
    # written as NIfTI by SimpleITK (which turns LPS into the file's RAS).
    expected["synthetic_cta"] = cta(os.path.join(OUT, "..", "volumes", "synthetic_cta.nii.gz"))
    with open(os.path.join(OUT, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)
    print("wrote", OUT)


main()
