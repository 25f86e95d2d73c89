# paper.yaml with the sign function instead of sat(S/Phi) in every loop of the controller
# (Phi = 0): the paper's Fig. 7 and Fig. 9. Compare with `quadtrack compare results/paper
# results/paper_sign`: the chattering of U2..U4 and the noise of the visual measurements are
# higher with the sign function, as the paper reports.
extends: paper.yaml

components:
  controller:
    parameters:
      Phi_x: 0.0
      Phi_y: 0.0
      Phi_z: 0.0
      Phi_phi: 0.0
      Phi_theta: 0.0
      Phi_psi: 0.0
