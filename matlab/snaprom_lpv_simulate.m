function [y, z, info] = snaprom_lpv_simulate(S, rho, u, varargin)
% SNAPROM_LPV_SIMULATE  Simulate a snaprom LPV model along a parameter trajectory (seed 003 eq. (20)).
%
%   y = snaprom_lpv_simulate(S, rho, u)
%   [y, z, info] = snaprom_lpv_simulate(S, rho, u, 'z0', z0, 'x0', x0, 'out_of_grid', policy)
%
%   S    the model: S = load('M.mat') of `snaprom export M.h5 --format mat -o M.mat`
%   rho  parameter trajectory, time-major: (T x n_rho); for n_rho = 1 any vector of T values; a
%        single row (1 x n_rho) is held for all T samples (frozen parameter)
%   u    inputs, time-major (T x n_u), absolute (not deviations)
%   y    outputs, time-major (T x n_y), absolute: y_k = ybar(rho_k) + ytilde_k
%   z    reduced deviation states (T x n_z), z(1,:) = z_0
%   info struct: outside_samples (samples with rho outside the grid), policy
%
%   Options: 'z0' initial reduced state (n_z, default 0); 'x0' a full-order initial state (n_x):
%   z_0 = W(rho_0)' (x_0 - xbar(rho_0)) when the export holds the test spaces W (BMD), else the
%   least-squares coordinates V \ (x_0 - xbar(rho_0)) (as `snaprom simulate` with a recorded x_0);
%   'out_of_grid' overrides the model's policy: 'error', 'clamp' or 'extrapolate'.
%
%   The recursion is that of libsrc/lpv/lpv_simulator.cc, step k the frozen model at rho_k with
%   matrices and trims interpolated entry-wise (linear / multilinear, or monotone cubic on 1-D grids):
%     ut_k  = u_k - ubar(rho_k),   ut_k+ = u_{k+1} - ubar(rho_k)    (u_{T+1} := u_T, input held)
%     y_k   = ybar(rho_k) + H z_k + D ut_k + P ut_k+
%     z_k+1 = F z_k + G ut_k + L ut_k+ + zbar(rho_k) - zbar(rho_{k+1})
%   Plain MATLAB / Octave: no toolbox needed.
  M = snaprom_model_prepare(S, 'snaprom_lpv_simulate');
  opts = snaprom_options('snaprom_lpv_simulate', struct('z0', [], 'x0', [], 'out_of_grid', M.out_of_grid), varargin);
  policy = opts.out_of_grid;
  if M.nu == 1 && isvector(u), u = u(:); end
  u = double(u);
  T = size(u, 1);
  if size(u, 2) ~= M.nu
    error('snaprom:input', 'snaprom_lpv_simulate: u is %d x %d, expected T x n_u with n_u = %d', size(u, 1), size(u, 2), M.nu);
  end
  if T < 1
    error('snaprom:input', 'snaprom_lpv_simulate: u has no samples');
  end
  rho = double(rho);
  if M.nr == 1 && isvector(rho), rho = rho(:); end
  if size(rho, 1) == 1 && T > 1, rho = repmat(rho, T, 1); end
  if size(rho, 1) ~= T || size(rho, 2) ~= M.nr
    error('snaprom:input', 'snaprom_lpv_simulate: rho is %d x %d, expected T x n_rho = %d x %d', ...
          size(rho, 1), size(rho, 2), T, M.nr);
  end
  bad = find(~all(isfinite([u, rho]), 2), 1);
  if ~isempty(bad)
    error('snaprom:input', 'snaprom_lpv_simulate: non-finite input or parameter at sample %d', bad);
  end
  if ~isempty(opts.z0) && ~isempty(opts.x0)
    error('snaprom:input', 'snaprom_lpv_simulate: give z0 or x0, not both');
  end
  zk = zeros(M.nz, 1);
  if ~isempty(opts.z0)
    if numel(opts.z0) ~= M.nz
      error('snaprom:input', 'snaprom_lpv_simulate: z0 has %d entries, n_z = %d', numel(opts.z0), M.nz);
    end
    zk = double(opts.z0(:));
  elseif ~isempty(opts.x0)
    zk = initial_state(M, rho(1, :), double(opts.x0(:)), policy);
  end
  y = zeros(T, M.ny);
  z = zeros(T, M.nz);
  [cur, outside] = snaprom_model_at(M, rho(1, :), policy);
  n_out = double(outside);
  alg = M.algebraic;
  for k = 1:T
    last = k == T;
    ut = u(k, :)' - cur.ubar;
    ut1 = u(min(k + 1, T), :)' - cur.ubar;
    z(k, :) = zk';
    % seed 003 eq. (20), output equation
    yk = cur.ybar + cur.H * zk + cur.D * ut;
    if alg, yk = yk + cur.P * ut1; end
    y(k, :) = yk';
    if last, break; end
    % state equation; the trim difference moves z to the trim of rho_{k+1}
    zn = cur.F * zk + cur.G * ut;
    if alg, zn = zn + cur.L * ut1; end
    zn = zn + cur.zbar;
    if any(rho(k + 1, :) ~= rho(k, :))
      [cur, outside] = snaprom_model_at(M, rho(k + 1, :), policy);
    end
    n_out = n_out + outside;
    zk = zn - cur.zbar;
  end
  info = struct('outside_samples', n_out, 'policy', policy);
  if n_out > 0
    warning('snaprom:outside_grid', '%d of %d samples have rho outside the grid (%s)', n_out, T, policy);
  end
end

function z0 = initial_state(M, rho0, x0, policy)
% z_0 = W(rho_0)' (x_0 - xbar(rho_0)) (seed 003 Sec. 3.2), else V \ (x_0 - xbar(rho_0)).
  m = snaprom_model_at(M, rho0, policy);
  if isfield(m, 'W')
    nx = size(m.W, 1);
  elseif ~isempty(M.V)
    nx = size(M.V, 1);
  else
    error('snaprom:input', 'snaprom_lpv_simulate: the export has neither test spaces W nor a basis V; use z0');
  end
  if numel(x0) ~= nx
    error('snaprom:input', 'snaprom_lpv_simulate: x0 has %d entries, the model has n_x = %d', numel(x0), nx);
  end
  dx = x0;
  if isfield(m, 'xbar') && numel(m.xbar) == nx
    dx = dx - m.xbar;
  end
  if isfield(m, 'W')
    z0 = m.W' * dx;
  else
    z0 = M.V \ dx;
  end
end
