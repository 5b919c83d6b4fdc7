# A label volume with three vessel labels (a trunk and two branches) for scripts/bench volume:
# usage: make_vessels.py SIZE OUT.nii.gz
import sys, numpy as np, nibabel as nib
n = int(sys.argv[1]) if len(sys.argv) > 1 else 128
out = sys.argv[2] if len(sys.argv) > 2 else "vessels.nii.gz"
i, j, k = np.meshgrid(*[np.arange(n, dtype=np.float32)] * 3, indexing="ij")
s = n / 128.0
def tube(p0, p1, r):
    p0, p1 = np.array(p0) * s, np.array(p1) * s
    d = p1 - p0; L = np.linalg.norm(d); d /= L
    v = np.stack([i - p0[0], j - p0[1], k - p0[2]], -1)
    t = np.clip(v @ d, 0, L)
    dist = np.linalg.norm(v - t[..., None] * d, axis=-1)
    return dist <= r * s
lab = np.zeros((n, n, n), np.uint8)
lab[tube((64, 64, 10), (64, 64, 70), 10)] = 1        # common trunk
lab[tube((64, 64, 70), (30, 50, 118), 7)] = 2        # left branch
lab[tube((64, 64, 70), (100, 80, 115), 6)] = 3       # right branch
aff = np.diag([-0.6, -0.6, 0.8, 1.0]); aff[:3, 3] = [40, 60, -30]
img = nib.Nifti1Image(lab, aff); img.set_sform(aff, 1); img.set_qform(aff, 1)
nib.save(img, out)
print(out, {v: int((lab == v).sum()) for v in (1, 2, 3)})
