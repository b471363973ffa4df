"""The stereo tracker's check tooling (GL): a synthetic rig rendered with our renderer (``rig``) and the check
that tracks the rendered dancer's feet and compares them with the truth (``check``). The tracker itself
(``game.input.tracker``) needs no GL."""
