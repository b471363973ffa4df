"""A synthetic stereo rig rendered with our renderer: two virtual cameras with known intrinsics and
extrinsics see the mat with its corner markers and the virtual dancer (``game.dancer``'s figure) wearing
a marker plate on each shoe, attached to the foot's bone so it moves and tilts with it; or a chessboard.

Cameras follow OpenCV's conventions (x right, y down, z forward; pixel centres at integer
coordinates), so what the rig renders is what a real calibrated rig would see: ``clip_from_world``
turns K, R, t into the GL clip transform that puts a world point exactly where ``cv2.projectPoints``
does. Images are rendered with 4x multisampling and read back as RGB arrays, top row first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from OpenGL import GL

from game.dancer.skeleton import Skeleton
from game.input.tracker.dancer_path import MAT_FROM_DANCER, foot_frames
from game.input.tracker.interface import FEET
from game.input.tracker.mat import FOOT_PLATE_SIZE, foot_from_marker
from game.input.tracker.rig_calibration import ChessboardSpec, StereoCalibration
from game.input.tracker.scene_images import MAT_EXTENT, chessboard_image, foot_plate_image, mat_image
from game.render.context import RenderContext
from game.render.dancer_view import DancerFigure
from game.render.math3d import translate

SAMPLES = 4
FLOOR_GREY = 0.42
PLATE_EDGE = (0.8, 0.8, 0.82)  # the marker plate's sides
PLATE_THICKNESS = 0.008
LIGHT = np.array([0.3, 0.6, 1.0]) / np.linalg.norm([0.3, 0.6, 1.0])  # towards the light, from above the cameras
TILT = 0.8  # chessboard tilt range (radians) for calibration views


@dataclass(frozen=True)
class VirtualCamera:
    """A pinhole camera: intrinsics ``k``, world-to-camera rotation ``r`` and translation ``t``."""

    k: np.ndarray
    r: np.ndarray
    t: np.ndarray
    size: tuple[int, int]

    @staticmethod
    def looking_at(eye, target, size: tuple[int, int], focal_px: float, up=(0.0, 0.0, 1.0)) -> VirtualCamera:
        """A camera at ``eye`` looking at ``target`` (world z up), principal point at the image centre."""
        forward = np.asarray(target, float) - np.asarray(eye, float)
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, up)
        right /= np.linalg.norm(right)
        r = np.array([right, np.cross(forward, right), forward])
        k = np.array([[focal_px, 0.0, (size[0] - 1) / 2], [0.0, focal_px, (size[1] - 1) / 2], [0.0, 0.0, 1.0]])
        return VirtualCamera(k, r, -r @ np.asarray(eye, float), size)

    def clip_from_world(self, near: float = 0.05, far: float = 20.0) -> np.ndarray:
        """The GL clip transform (4x4) of this camera."""
        w, h = self.size
        fx, fy, cx, cy = self.k[0, 0], self.k[1, 1], self.k[0, 2], self.k[1, 2]
        projection = np.array([
            [2 * fx / w, 0.0, (w - 2 * cx - 1) / w, 0.0],
            [0.0, 2 * fy / h, -(h - 2 * cy - 1) / h, 0.0],
            [0.0, 0.0, -(far + near) / (far - near), -2 * far * near / (far - near)],
            [0.0, 0.0, -1.0, 0.0]])
        view = np.eye(4)
        view[:3, :3], view[:3, 3] = self.r, self.t
        return projection @ np.diag([1.0, -1.0, -1.0, 1.0]) @ view


def default_cameras(size: tuple[int, int] = (640, 480)) -> tuple[VirtualCamera, VirtualCamera]:
    """The rig: two cameras 0.6 m apart, 1.3 m in front of the mat and 1.7 m up, aimed at its centre.

    (A 1.2 m baseline sees past a front leg to a foot behind it, but loses more feet behind the other shin
    on the left and right panels: measured, it hides feet twice as often.)"""
    focal = 1.1 * size[0]
    target = (0.0, -0.05, 0.0)
    return (VirtualCamera.looking_at((-0.3, 1.3, 1.7), target, size, focal),
            VirtualCamera.looking_at((0.3, 1.3, 1.7), target, size, focal))


def true_calibration(cameras: tuple[VirtualCamera, VirtualCamera]) -> StereoCalibration:
    """The rig's exact calibration (the right camera's pose in the left camera's frame)."""
    a, b = cameras
    r = b.r @ a.r.T
    return StereoCalibration(a.size, a.k, np.zeros(4), b.k, np.zeros(4), r, b.t - r @ a.t)


def _quad(x0: float, y0: float, x1: float, y1: float, z: float = 0.0, shade: float = 1.0) -> dict:
    """A horizontal rectangle with uv (0, 0) at (x0, y0)."""
    pos = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], float)
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    return {"in_pos": pos[[0, 1, 2, 0, 2, 3]], "in_uv": uv[[0, 1, 2, 0, 2, 3]], "in_shade": np.full(6, shade)}


def _box_sides(w: float, length: float, h: float) -> dict:
    """The four sides of a box standing on z = 0, centred on the origin (uv unused)."""
    x, y = w / 2, length / 2
    faces = [([x, -y], [x, y], 0.7), ([-x, y], [-x, -y], 0.7), ([x, y], [-x, y], 0.9), ([-x, -y], [x, -y], 0.55)]
    pos, shade = [], []
    for a, b, s in faces:
        quad = [[*a, 0], [*b, 0], [*b, h], [*a, h]]
        pos += [quad[i] for i in (0, 1, 2, 0, 2, 3)]
        shade += [s] * 6
    return {"in_pos": np.array(pos, float), "in_uv": np.zeros((len(pos), 2)), "in_shade": np.array(shade)}


class SyntheticRig:
    """Renders stereo pairs of the mat and the dancer (player 0), or of a chessboard."""

    def __init__(self, ctx: RenderContext, cameras: tuple[VirtualCamera, VirtualCamera] | None = None,
                 chessboard: ChessboardSpec | None = None) -> None:
        self.ctx = ctx
        self.cameras = cameras or default_cameras()
        self.chessboard = chessboard or ChessboardSpec()
        size = self.cameras[0].size
        self._objects = []
        self.program = self._own(ctx.load_program("tracker_scene"))
        self.body_program = self._own(ctx.load_program("tracker_body"))
        self.figure = self._own(DancerFigure(ctx, MAT_FROM_DANCER))
        self._msaa = self._own(ctx.framebuffer([self._own(ctx.renderbuffer(size, "rgba8", SAMPLES))],
                                               self._own(ctx.renderbuffer(size, "depth24", SAMPLES))))
        self._resolve = self._own(ctx.framebuffer([self._own(ctx.texture2d(size, 3))]))
        self._white = self._texture(np.full((1, 1, 3), 255, np.uint8), "nearest")
        self._mat = self._texture(mat_image())
        self._plates = [self._texture(foot_plate_image(0, f)) for f in range(FEET)]
        board, (bw, bh) = chessboard_image(self.chessboard)
        self._board = self._texture(board)
        s = self.chessboard.square
        shapes = {
            "floor": _quad(-3.0, -3.0, 3.0, 3.0, -0.004),
            "mat": _quad(-MAT_EXTENT / 2, -MAT_EXTENT / 2, MAT_EXTENT / 2, MAT_EXTENT / 2),
            "plate": _quad(-FOOT_PLATE_SIZE / 2, -FOOT_PLATE_SIZE / 2, FOOT_PLATE_SIZE / 2, FOOT_PLATE_SIZE / 2),
            "plate_sides": _box_sides(FOOT_PLATE_SIZE, FOOT_PLATE_SIZE, PLATE_THICKNESS),
            "board": _quad(-2 * s, -2 * s, bw - 2 * s, bh - 2 * s),
        }
        self._meshes = {name: self._own(ctx.mesh(data, label=f"tracker:{name}")) for name, data in shapes.items()}
        self._clip = [camera.clip_from_world() for camera in self.cameras]

    def _own(self, obj):
        self._objects.append(obj)
        return obj

    def _texture(self, image: np.ndarray, filter: str = "mipmap"):
        """Upload a map-view image (row 0 at +y) so that v = 0 is its bottom row."""
        return self._own(self.ctx.texture2d((image.shape[1], image.shape[0]), 3, data=np.flipud(image).copy(),
                                            filter=filter))

    def render_dancer(self, skeleton: Skeleton) -> tuple[np.ndarray, np.ndarray]:
        """Both cameras' images of the mat and the dancer posed by ``skeleton`` (dancer frame, (J, 4, 4)),
        a marker plate on each shoe at the mount of ``mat.foot_from_marker``."""
        items = [("floor", self._white, (FLOOR_GREY,) * 3, np.eye(4)), ("mat", self._mat, (1, 1, 1), np.eye(4))]
        for foot, frame in enumerate(foot_frames(skeleton)):
            marker = frame @ foot_from_marker()
            items += [("plate_sides", self._white, PLATE_EDGE, marker @ translate(0.0, 0.0, -PLATE_THICKNESS)),
                      ("plate", self._plates[foot], (1, 1, 1), marker)]
        return self._render(items, self.figure.body_items(skeleton))

    def render_board(self, board_to_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Both cameras' images of the chessboard held at a pose (4x4, board frame: first inner corner at
        the origin, corners along +x and +y); no floor, which a low board would dip into."""
        return self._render([("board", self._board, (1, 1, 1), board_to_world)])

    def board_poses(self, count: int = 12, seed: int = 1) -> list[np.ndarray]:
        """Varied chessboard poses 1.1 to 2 m in front of the rig, across its view, tilted up to ~30 deg."""
        rng = np.random.default_rng(seed)
        spec = self.chessboard
        half = np.array([(spec.cols - 1) * spec.square / 2, (spec.rows - 1) * spec.square / 2, 0.0])
        eye = np.mean([-c.r.T @ c.t for c in self.cameras], axis=0)
        forward = np.mean([c.r[2] for c in self.cameras], axis=0)
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, (0.0, 0.0, 1.0))
        right /= np.linalg.norm(right)
        axes = np.array([right, np.cross(forward, right), forward])  # the rig's right, down, forward
        poses = []
        for _ in range(count):
            d = rng.uniform(1.1, 2.0)
            center = eye + axes[2] * d + axes[0] * rng.uniform(-0.12, 0.12) * d + axes[1] * rng.uniform(-0.08, 0.08) * d
            base = np.column_stack([-axes[0], axes[1], -axes[2]])  # facing the rig, upright
            rotation = base @ _rotation(rng.uniform(-1.0, 1.0, 3) * np.array([TILT, TILT, 0.3]))
            pose = np.eye(4)
            pose[:3, :3], pose[:3, 3] = rotation, center - rotation @ half
            poses.append(pose)
        return poses

    def _render(self, items: list, body: list = ()) -> tuple[np.ndarray, np.ndarray]:
        """Draw textured ``items`` (mesh name, texture, tint, model) and the lit ``body`` (the figure's
        DrawItems: colours from their palette texture) through each camera."""
        ctx = self.ctx
        ctx.enable(GL.GL_DEPTH_TEST)
        ctx.disable(GL.GL_BLEND)
        self.body_program.update({"u_light": LIGHT, "u_palette": 0})
        self.program["u_texture"] = 0
        images = []
        for clip in self._clip:
            self._msaa.clear((0.1, 0.1, 0.12, 1.0))
            for mesh, texture, tint, model in items:
                texture.use(0)
                self.program["u_tint"] = tint
                self.program["u_mvp"] = clip @ model
                self._meshes[mesh].render(self.program)
            for item in body:
                item.material.texture.use(0)
                self.body_program["u_mvp"] = clip @ item.model
                self.body_program["u_model"] = item.model
                item.mesh.render(self.body_program)
            self._msaa.blit_to(self._resolve)
            images.append(self._resolve.read_rgb())
        ctx.reset_state()
        return images[0], images[1]

    def release(self) -> None:
        """Release every GL object the rig made."""
        for obj in reversed(self._objects):
            obj.release()
        self._objects.clear()


def _rotation(rvec: np.ndarray) -> np.ndarray:
    """The rotation matrix of a rotation vector (Rodrigues)."""
    angle = float(np.linalg.norm(rvec))
    if angle < 1e-12:
        return np.eye(3)
    kx, ky, kz = rvec / angle
    k = np.array([[0, -kz, ky], [kz, 0, -kx], [-ky, kx, 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
