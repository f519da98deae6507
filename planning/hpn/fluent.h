#pragma once

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>

#include "planning/hpn/world.h"

namespace pickplace::planning::hpn {

class Fluent;

/// One kind of fluent of a domain (ScannedTable, Holding(X), ClearX(R, {exceptions}), ...): an
/// immutable logical statement about the world. A domain derives one class per kind. Its Name()
/// is its identity: two fluents of the same type with the same name are the same fluent, so the
/// name must spell every argument (regions and motions by a unique id).
class FluentBase {
 public:
  virtual ~FluentBase() = default;

  /// The printable name and identity, e.g. "ClearX(loc_back, {thing1})".
  virtual std::string Name() const = 0;

  /// True when the fluent holds in `world`. May throw std::invalid_argument (via WorldAs) when
  /// `world` is another domain's world.
  virtual bool Holds(const World& world) const = 0;

  /// True when this fluent being true guarantees `other` is true, e.g. ClearX(R, {a}) entails
  /// ClearX(R, {a, b}). Identity is handled by Fluent::Entails; the default says nothing more.
  virtual bool Entails(const Fluent& other) const;

  /// True when this fluent and `other` cannot hold together, e.g. Holding(a) and
  /// Holding(Nothing). Need not be symmetric: the engine asks both fluents. Default: false.
  virtual bool Contradicts(const Fluent& other) const;

  /// Equality beyond the dynamic type, which the engine has already compared. Default: names.
  virtual bool Equals(const FluentBase& other) const;

 protected:
  FluentBase() = default;
  FluentBase(const FluentBase&) = default;
  FluentBase& operator=(const FluentBase&) = default;
};

/// A fluent as a value: cheap to copy (it shares its immutable FluentBase), hashable, ordered by
/// name, usable in goal sets and hash maps.
class Fluent {
 public:
  /// Wraps `impl`. Throws std::invalid_argument when it is null.
  explicit Fluent(std::shared_ptr<const FluentBase> impl);

  /// Builds a fluent of kind T from T's constructor arguments.
  template <class T, class... Args>
  static Fluent Make(Args&&... args) {
    return Fluent(std::make_shared<const T>(std::forward<Args>(args)...));
  }

  /// The printable name (and identity), computed once.
  const std::string& Name() const { return name_; }
  /// A hash consistent with operator==.
  std::size_t Hash() const { return hash_; }

  /// True when the fluent holds in `world` (uncached; the search caches per world).
  bool Holds(const World& world) const { return impl_->Holds(world); }
  /// True when this fluent is `other` or its kind says it entails `other`.
  bool Entails(const Fluent& other) const;
  /// True when either fluent says the two contradict (symmetric).
  bool Contradicts(const Fluent& other) const;

  /// The kind's own object when it is a T, else nullptr (schemas dispatch on this).
  template <class T>
  const T* As() const {
    return dynamic_cast<const T*>(impl_.get());
  }
  /// The kind's own object.
  const FluentBase& impl() const { return *impl_; }

  friend bool operator==(const Fluent& a, const Fluent& b);
  friend bool operator!=(const Fluent& a, const Fluent& b) { return !(a == b); }
  /// Canonical order: by name, then by dynamic type.
  friend bool operator<(const Fluent& a, const Fluent& b);

 private:
  std::shared_ptr<const FluentBase> impl_;
  std::string name_;
  std::size_t hash_ = 0;
};

/// Hash functor for unordered containers of fluents.
struct FluentHash {
  std::size_t operator()(const Fluent& fluent) const { return fluent.Hash(); }
};

/// Prints the fluent's name.
std::ostream& operator<<(std::ostream& out, const Fluent& fluent);

/// The negation ¬f of a fluent: holds exactly when f does not. ¬f entails ¬g when g entails f;
/// ¬f contradicts every g that entails f (in particular f itself).
class NotFluent : public FluentBase {
 public:
  explicit NotFluent(Fluent inner) : inner_(std::move(inner)) {}

  /// The negated fluent.
  const Fluent& inner() const { return inner_; }

  std::string Name() const override { return "not " + inner_.Name(); }
  bool Holds(const World& world) const override { return !inner_.Holds(world); }
  bool Entails(const Fluent& other) const override;
  bool Contradicts(const Fluent& other) const override;
  bool Equals(const FluentBase& other) const override;

 private:
  Fluent inner_;
};

/// ¬f, with ¬¬f simplified to f. Used for results such as Remove's ¬Overlaps(X, R) and side
/// effects such as Place's ¬LookedAt(X).
Fluent Not(const Fluent& fluent);

}  // namespace pickplace::planning::hpn
